// The one interface of every network (model/network.hpp): each registered architecture is built
// by its name, runs a scan, trains through the interface alone (its stages, its optimisers, a
// critic where it has one) and comes back from its checkpoint; the rules it declares hold for
// what it does; polar outputs land in their own columns; filled-polar inputs fill every empty
// pixel as a naive loop does.
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <string>
#include <tuple>

#include "core/error.hpp"
#include "model/checkpoint.hpp"
#include "model/network.hpp"
#include "test_util.hpp"

namespace glidr::model {
namespace {

constexpr double kTestPi = 3.14159265358979323846;

NetOptions options_of(const Architecture& a) {
  NetOptions o;
  o.arch = a.name;
  o.widths = {16, 32, 32, 64};
  o.decoder = {32, 16};
  o.k = 8;
  return o;  // 16 x 128 nodes: every architecture's image
}

struct Scans {
  torch::Tensor input;
  LossTarget target;
};

Scans random_scans(std::int64_t B, const NetOptions& o) {
  const std::int64_t N = std::int64_t(o.height) * o.width;
  Scans s;
  s.target.xyz = 0.3 * torch::randn({B, N, 3});
  s.input = s.target.xyz + 0.05 * torch::randn({B, N, 3});
  s.target.static_valid = torch::rand({B, N}) > 0.2;
  s.target.input_valid = torch::rand({B, N}) > 0.1;
  s.target.both_valid = s.target.static_valid & s.target.input_valid;
  return s;
}

double sum_of(const std::vector<torch::Tensor>& tensors) {
  double sum = 0;
  for (const auto& t : tensors) sum += t.sum().item<double>();
  return sum;
}

TEST(Network, TheRegistryNamesEveryArchitectureAndRefusesOthers) {
  EXPECT_EQ(architecture_names(), "glidr, cnn, dslr, moves, topoae");
  for (const auto& a : architectures()) EXPECT_EQ(&architecture(a.name), &a);
  EXPECT_ERROR_MENTIONS(architecture("transformer"), "unknown architecture 'transformer'",
                        "glidr, cnn, dslr, moves, topoae");
}

TEST(Network, EveryArchitectureRunsAScanAndTrainsThroughTheInterfaceAlone) {
  for (const auto& a : architectures()) {
    SCOPED_TRACE(a.name);
    torch::manual_seed(1);
    const NetOptions o = options_of(a);
    Generator net(o);
    EXPECT_EQ(net.options().arch, a.name);
    auto& network = net.network();
    const auto s = random_scans(4, o);
    net.module()->train();
    const auto out = net.forward(s.input, s.target.input_valid);
    EXPECT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{4, 2048, 3}));
    EXPECT_EQ(out.return_logit.sizes(), (std::vector<std::int64_t>{4, 2048}));

    // Every stage: its optimisers are the run's where the architecture follows the run, its
    // release's otherwise; a step on its loss moves what its optimiser holds.
    const AdamSettings run{0.0123, 0};
    for (int stage = a.stages == 1 ? 0 : 1; stage <= (a.stages == 1 ? 0 : a.stages); ++stage) {
      SCOPED_TRACE(stage);
      network.begin_stage(stage);
      auto optimisers = network.optimisers(stage, run);
      ASSERT_TRUE(optimisers.network);
      const double lr = static_cast<torch::optim::AdamOptions&>(optimisers.network->param_groups()[0].options()).lr();
      EXPECT_EQ(lr == run.lr, !a.own_adam);
      EXPECT_EQ(optimisers.scheduled, !a.own_adam);
      if (optimisers.critic) {
        const auto critic = network.critic_loss(s.input, s.target);
        ASSERT_TRUE(std::isfinite(critic.total.item<double>()));
        optimisers.critic->zero_grad();
        critic.total.backward();
        optimisers.critic->step();
      } else {
        EXPECT_ERROR_MENTIONS(network.critic_loss(s.input, s.target), "has no critic");
      }
      const auto terms = network.training_loss(s.input, s.target, LossOptions{Topology::None}, stage);
      ASSERT_TRUE(std::isfinite(terms.total.item<double>()));
      EXPECT_GT(terms.l1, 0);
      std::vector<torch::Tensor> held;
      for (const auto& group : optimisers.network->param_groups())
        for (const auto& p : group.params()) held.push_back(p);
      const double before = sum_of(held);
      optimisers.network->zero_grad();
      terms.total.backward();
      optimisers.network->step();
      EXPECT_NE(sum_of(held), before);
    }
    EXPECT_ANY_THROW(network.begin_stage(a.stages == 1 ? 1 : a.stages + 1));

    // The validation terms are the loss's own: finite, and the L1 of forward's output.
    torch::NoGradGuard no_grad;
    net.module()->eval();
    const auto t = network.loss_tensors(s.input, s.target, LossOptions{Topology::None});
    const auto plain = model::loss_tensors(net.forward(s.input, s.target.input_valid), s.target, {Topology::None});
    EXPECT_NEAR(t.l1.item<double>(), plain.l1.item<double>(), 1e-4 * plain.l1.item<double>());
    EXPECT_EQ(t.topo_latent.defined(), a.latent_term);
  }
}

TEST(Network, EveryArchitectureComesBackFromItsCheckpoint) {
  test::TempDir dir;
  for (const auto& a : architectures()) {
    SCOPED_TRACE(a.name);
    torch::manual_seed(2);
    Generator net(options_of(a));
    net.network().begin_stage(a.stages == 1 ? 0 : a.stages);
    CheckpointMeta meta;
    meta.config = {{"net", to_json(net.options())}};
    const auto path = dir / (std::string(a.name) + ".pt");
    save_checkpoint(path, net, nullptr, meta);
    auto loaded = load_generator(path);
    EXPECT_EQ(loaded.options().arch, a.name);
    const auto s = random_scans(2, net.options());
    torch::NoGradGuard no_grad;
    net.module()->eval();
    EXPECT_TRUE(torch::equal(net.forward(s.input, s.target.input_valid).xyz,
                             loaded.forward(s.input, s.target.input_valid).xyz));
  }
}

TEST(Network, AnInferenceCheckpointRunsAsTheRunsOwnWithoutItsCriticAndCannotBeResumed) {
  test::TempDir dir;
  for (const auto& a : architectures()) {
    SCOPED_TRACE(a.name);
    torch::manual_seed(3);
    Generator net(options_of(a));
    net.network().begin_stage(a.stages == 1 ? 0 : a.stages);
    torch::optim::Adam adam(net.module()->parameters());
    CheckpointMeta meta;
    meta.config = {{"net", to_json(net.options())}};
    meta.epochs_done = 4;
    const auto run = dir / (std::string(a.name) + "-best.pt"), shipped = dir / (std::string(a.name) + "-model.pt");
    save_checkpoint(run, net, &adam, meta);
    export_inference_checkpoint(run, shipped);
    // The same outputs, the same metadata, marked inference only.
    auto loaded = load_generator(shipped);
    const auto s = random_scans(2, net.options());
    {
      torch::NoGradGuard no_grad;
      net.module()->eval();
      EXPECT_TRUE(torch::equal(net.forward(s.input, s.target.input_valid).xyz,
                               loaded.forward(s.input, s.target.input_valid).xyz));
    }
    const CheckpointMeta read = read_checkpoint_meta(shipped);
    EXPECT_TRUE(read.inference_only);
    EXPECT_EQ(read.epochs_done, 4);
    EXPECT_FALSE(read_checkpoint_meta(run).inference_only);
    // Smaller by the optimiser's state and what inference does not run: the critics, and in
    // DSLR's stage 3 its static encoder.
    const auto dropped = net.network().training_only_modules();
    std::int64_t kept = 0, critic = 0;
    for (const auto& p : net.module()->named_parameters()) {
      const bool training_only = std::any_of(dropped.begin(), dropped.end(),
                                             [&](const std::string& m) { return p.key().rfind(m + ".", 0) == 0; });
      (training_only ? critic : kept) += p.value().numel();
    }
    const std::string arch = a.name;
    EXPECT_EQ(critic > 0, arch == "dslr" || arch == "moves");
    if (arch == "dslr") {
      EXPECT_EQ(dropped, (std::vector<std::string>{"discriminator", "encoder_static"}));
    }
    const auto size = std::int64_t(std::filesystem::file_size(shipped));
    EXPECT_GT(size, 4 * kept);
    EXPECT_LT(size, 4 * kept + 4 * critic / 2 + 200000);
    // Nothing to resume from.
    Generator again(options_of(a));
    torch::optim::Adam resumed(again.module()->parameters());
    const std::string name = shipped.filename().string();
    EXPECT_ERROR_MENTIONS(load_checkpoint(shipped, again, &resumed), name.c_str(), "inference checkpoint");
  }
}

TEST(Network, AnArchitectureInStagesSplitsEveryRunIntoThemAndTheOthersHaveNone) {
  for (const auto& a : architectures()) {
    SCOPED_TRACE(a.name);
    EXPECT_EQ(a.stages > 1, a.stage_epochs != nullptr);
    if (!a.stage_epochs) continue;
    for (int epochs : {3, 6, 7, 20}) {
      const auto split = a.stage_epochs(epochs);
      EXPECT_EQ(int(split.size()), a.stages);
      EXPECT_EQ(std::accumulate(split.begin(), split.end(), 0), epochs);
      for (int e : split) EXPECT_GE(e, 1);
    }
  }
}

TEST(NetIo, PolarOutputsPutEachPointInItsOwnColumnAtItsRangeAndHeight) {
  torch::manual_seed(6);
  NetOptions o;
  o.coordinates = "polar";
  o.height = 4;
  o.width = 32;
  const std::int64_t N = o.height * o.width;
  const auto y = torch::cat(
      {torch::rand({2, N, 1}) * 3 + 0.1, torch::randn({2, N, 1}), torch::randn({2, N, 1}), torch::randn({2, N, 1})}, 2);
  NetOutput out;
  split_node_outputs(y, torch::Tensor(), o, out);
  ASSERT_EQ(out.xyz.sizes(), (std::vector<std::int64_t>{2, N, 3}));
  EXPECT_TRUE(torch::equal(out.return_logit, y.select(2, 3)));
  for (std::int64_t b = 0; b < 2; ++b) {
    for (std::int64_t p = 0; p < N; ++p) {
      const double x = out.xyz[b][p][0].item<double>(), yy = out.xyz[b][p][1].item<double>();
      // The projection's own column (data/projection.cpp): u = W / 2 - atan2(y, x) W / (2 pi).
      const double u = 0.5 * o.width - std::atan2(yy, x) * o.width / (2 * kTestPi);
      EXPECT_EQ(std::int64_t(std::floor(u)), p % o.width) << p;
      EXPECT_NEAR(std::hypot(x, yy), y[b][p][0].item<double>(), 1e-5);
      EXPECT_EQ(out.xyz[b][p][2].item<float>(), y[b][p][1].item<float>());
    }
  }
  // No offset: the column's centre.
  auto centred = y.clone();
  centred.select(2, 2).zero_();
  split_node_outputs(centred, torch::Tensor(), o, out);
  const double u = 0.5 * o.width - std::atan2(out.xyz[0][5][1].item<double>(), out.xyz[0][5][0].item<double>()) *
                                       o.width / (2 * kTestPi);
  EXPECT_NEAR(u, 5.5, 1e-4);
}

TEST(NetIo, PolarCoordinatesAndTheInputImageTravelInTheOptions) {
  // (key, the member, a value, the default of checkpoints without the key, the error of a bad one)
  for (auto [key, member, value, old_default, error] :
       {std::tuple{"coordinates", &NetOptions::coordinates, "polar", "xyz", "coordinates must be xyz or polar"},
        {"input", &NetOptions::input, "filled-polar", "xyz", "input must be xyz or filled-polar"}}) {
    NetOptions o;
    o.*member = value;
    EXPECT_EQ(net_options_from_json(to_json(o), "set.pt").*member, value) << key;
    auto old = to_json(NetOptions{});
    old.erase(key);
    EXPECT_EQ(net_options_from_json(old, "old.pt").*member, old_default) << key;
    auto bad = to_json(o);
    bad[key] = "spherical";
    EXPECT_ERROR_MENTIONS(net_options_from_json(bad, "bad.pt"), "bad.pt", error);
  }
}

/// The releases' remove_zeros as a loop over pixels (the oracle of fill_empty_pixels): each pass,
/// every empty pixel with a non-empty pixel in its 5 x 5 window takes the farthest one's range and
/// height, as they were before the pass.
std::pair<std::vector<float>, std::vector<float>> naive_fill(std::vector<float> range, std::vector<float> height,
                                                             std::vector<bool> empty, int h, int w) {
  for (bool any = true; any;) {
    any = false;
    auto next_range = range, next_height = height;
    auto next_empty = empty;
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        if (!empty[std::size_t(r * w + c)]) continue;
        int best = -1;
        for (int dr = -2; dr <= 2; ++dr) {
          for (int dc = -2; dc <= 2; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || rr >= h || cc < 0 || cc >= w || empty[std::size_t(rr * w + cc)]) continue;
            if (best < 0 || range[std::size_t(rr * w + cc)] > range[std::size_t(best)]) best = rr * w + cc;
          }
        }
        if (best < 0) continue;
        next_range[std::size_t(r * w + c)] = range[std::size_t(best)];
        next_height[std::size_t(r * w + c)] = height[std::size_t(best)];
        next_empty[std::size_t(r * w + c)] = false;
        any = true;
      }
    }
    range = next_range, height = next_height, empty = next_empty;
  }
  for (std::size_t i = 0; i < range.size(); ++i) {
    if (empty[i]) range[i] = height[i] = 0;  // a scan with no return
  }
  return {range, height};
}

TEST(Network, EveryArchitectureThatReadsARangeImageRunsOnFilledPolarInputs) {
  int readers = 0;
  for (const auto& a : architectures()) {
    if (!a.reads_a_range_image) continue;
    ++readers;
    auto o = options_of(a);
    o.input = "filled-polar";
    const auto s = random_scans(2, o);
    const auto out = Generator(o).forward(s.input, s.target.input_valid);
    EXPECT_EQ(out.xyz.sizes(), s.input.sizes()) << a.name;
  }
  EXPECT_EQ(readers, 3);  // cnn, dslr, moves
}

TEST(NetIo, FilledPolarInputsMatchANaiveFillOfEveryEmptyPixel) {
  torch::manual_seed(8);
  NetOptions o;
  o.input = "filled-polar";
  o.height = 16;
  o.width = 32;
  const std::int64_t B = 3, N = o.height * o.width;
  const auto xyz = torch::randn({B, N, 3});
  auto valid = torch::rand({B, N}) > 0.7;  // mostly empty: fills take several passes
  valid[1].fill_(false);                   // a scan with no return
  valid[2].fill_(false);
  valid[2][5] = true;  // one return fills the whole image, from a corner
  const auto image = nodes_as_image(xyz, valid, o);
  ASSERT_EQ(image.sizes(), (std::vector<std::int64_t>{B, 2, o.height, o.width}));
  EXPECT_EQ(input_channels(o), 2);
  for (std::int64_t b = 0; b < B; ++b) {
    std::vector<float> range(std::size_t(N), 0.f), height(std::size_t(N), 0.f);
    std::vector<bool> empty(static_cast<std::size_t>(N));
    for (std::int64_t p = 0; p < N; ++p) {
      empty[std::size_t(p)] = !valid[b][p].item<bool>();
      if (empty[std::size_t(p)]) continue;
      range[std::size_t(p)] = std::hypot(xyz[b][p][0].item<float>(), xyz[b][p][1].item<float>());
      height[std::size_t(p)] = xyz[b][p][2].item<float>();
    }
    const auto [want_range, want_height] = naive_fill(range, height, empty, o.height, o.width);
    for (std::int64_t p = 0; p < N; ++p) {
      const auto r = p / o.width, c = p % o.width;
      ASSERT_NEAR(image[b][0][r][c].item<float>(), want_range[std::size_t(p)], 1e-6) << b << " " << p;
      ASSERT_EQ(image[b][1][r][c].item<float>(), want_height[std::size_t(p)]) << b << " " << p;
    }
  }
  EXPECT_EQ(image[1].abs().sum().item<float>(), 0.f);
  EXPECT_TRUE((image[2][0] == image[2][0][0][5]).all().item<bool>());  // every pixel the one return's
  // x, y, z images are the zeroed nodes, unchanged.
  o.input = "xyz";
  EXPECT_EQ(input_channels(o), 3);
  EXPECT_TRUE(torch::equal(nodes_as_image(xyz, valid, o),
                           (xyz * valid.unsqueeze(-1)).view({B, o.height, o.width, 3}).permute({0, 3, 1, 2})));
}

}  // namespace
}  // namespace glidr::model
