#include "bench/figures/model_workloads.hpp"

#include <ATen/CPUGeneratorImpl.h>
#include <cblas.h>
#include <torch/torch.h>

#include <unistd.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <random>

#include "augment/augmenter.hpp"
#include "augment/default_model.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "metrics/emd.hpp"
#include "model/checkpoint.hpp"
#include "model/threads.hpp"
#include "topo/persistence_h0.hpp"

namespace glidr::bench {
namespace {

/// The real KITTI scan as the network's input, its 64 x 1024 image (rows by laser, `glidr
/// augment`'s default) strided to the network's height x width (16 x 128 sparse, 64 x 128
/// dense): [1, N, 3] normalised and valid.
std::pair<torch::Tensor, torch::Tensor> sample_input(const model::NetOptions& options) {
  auto image = data::ImageOptions::sparse("hdl64-rings");
  image.beam_stride = image.sensor.beams / options.height;
  image.col_stride = image.sensor.columns / options.width;
  const auto nodes =
      data::to_node_image(data::project_image(data::read_bin(kitti_sample_scan()), nullptr, image).image);
  auto xyz = torch::from_blob(const_cast<float*>(nodes.xyz.data()), {1, nodes.nodes(), 3}, torch::kFloat32).clone() /
             options.scale;
  auto valid = torch::from_blob(const_cast<std::uint8_t*>(nodes.valid.data()), {1, nodes.nodes()}, torch::kUInt8)
                   .to(torch::kBool);
  return {xyz, valid};
}

torch::Tensor every_pixel_valid(const torch::Tensor& input, const torch::Tensor& valid,
                                const model::NetOptions& options) {
  auto generator = at::detail::createCPUGenerator(1);  // its own: the global seed stays as it was
  const auto kept = valid[0].nonzero().squeeze(1), empty = (~valid[0]).nonzero().squeeze(1);
  const auto source = kept.index({torch::randint(kept.size(0), {empty.size(0)}, generator, torch::kLong)});
  auto full = input.clone();
  full[0].index_put_(
      {empty}, input[0].index({source}) + (torch::rand({empty.size(0), 3}, generator) - 0.5) * 0.5 / options.scale);
  return full;
}

}  // namespace

double glidr_flops(const model::NetOptions& o, double n) {
  double flops = 0, in = 3;
  for (int width : o.widths) {
    flops += 2 * n * n * in + 2 * n * in * 2 * width;
    in = width;
  }
  for (int hidden : o.decoder) {
    flops += 2 * n * in * hidden;
    in = hidden;
  }
  return flops + 2 * n * in * (o.return_head ? 4 : 3);
}

double sgemm_ms(double flops, int repeats) {
  const int m = int(std::cbrt(flops / 2));
  std::vector<float> a(std::size_t(m) * m, 1.f), b(std::size_t(m) * m, 0.5f), c(std::size_t(m) * m);
  openblas_set_num_threads(2);
  const double ms = median_ms(
      [&] {
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, m, m, m, 1.f, a.data(), m, b.data(), m, 0.f, c.data(),
                    m);
      },
      repeats);
  openblas_set_num_threads(1);
  return ms;
}

Workload infer_workload(model::Generator& net, bool all_valid) {
  auto [input, valid] = sample_input(net.options());
  if (all_valid) {
    input = every_pixel_valid(input, valid, net.options());
    valid = torch::ones_like(valid);
  }
  Workload w{[&net, input, valid] {
               torch::NoGradGuard no_grad;
               net.forward(input, valid);
             },
             {}};
  w.facts["valid_nodes"] = valid.sum().item<std::int64_t>();
  w.facts["gflop"] = glidr_flops(net.options(), double(input.size(1))) / 1e9;
  return w;
}

Workload train_workload(model::Generator& net, model::Topology topology, int scans) {
  auto [input, valid] = sample_input(net.options());
  auto adam = std::make_shared<torch::optim::Adam>(net.module()->parameters(),
                                                   torch::optim::AdamOptions(1e-3).weight_decay(1e-4));
  const auto batch = input.repeat({scans, 1, 1}) + 0.001 * torch::randn({scans, input.size(1), 3});
  const auto batch_valid = valid.repeat({scans, 1});
  auto target = std::make_shared<model::LossTarget>(model::LossTarget{batch, batch_valid, batch_valid, {}, {}, {}});
  auto target_h0 = std::make_shared<std::vector<topo::H0Result>>();  // computed once per pair in training
  for (std::int64_t b = 0; b < scans; ++b) target_h0->push_back(model::target_h0(batch[b], batch_valid[b]));
  for (const auto& h0 : *target_h0) target->h0.push_back(&h0);
  model::LossOptions loss;
  loss.topology = topology;
  Workload w{[&net, adam, batch, batch_valid, target, target_h0, loss] {
               net.module()->train();
               const auto terms = model::glidr_loss(net.forward(batch, batch_valid), *target, loss);
               adam->zero_grad();
               terms.total.backward();
               adam->step();
             },
             {}};
  w.facts["scans"] = scans;
  return w;
}

Workload dslr_train_workload(int scans) {
  torch::manual_seed(0);
  model::NetOptions options;
  options.arch = "dslr";
  const auto [input, valid] = sample_input(options);
  model::LossTarget target{input.repeat({scans, 1, 1}), valid.repeat({scans, 1}), valid.repeat({scans, 1}), {}, {},
                           valid.repeat({scans, 1})};
  const auto dynamic = target.xyz + 0.01 * torch::randn_like(target.xyz);
  // One network in each stage, with that stage's optimiser as the trainer builds it (model::Network).
  struct Step {
    model::Generator net;
    std::shared_ptr<torch::optim::Adam> adam;
    int stage;
  };
  std::vector<Step> steps;
  for (int stage : {2, 3}) {
    model::Generator net(options);
    net.network().begin_stage(stage);
    steps.push_back({net, std::shared_ptr<torch::optim::Adam>(net.network().optimisers(stage, {}).network), stage});
  }
  Workload w{[steps, dynamic, target]() mutable {
               for (auto& step : steps) {
                 step.net.module()->train();
                 const auto terms = step.net.network().training_loss(dynamic, target, model::LossOptions{}, step.stage);
                 step.adam->zero_grad();
                 terms.total.backward();
                 step.adam->step();
               }
             },
             {}};
  w.facts["scans"] = 2 * scans;  // one stage-2 and one stage-3 step
  return w;
}

Workload h0_workload(int points) {
  std::mt19937_64 rng(3);
  std::normal_distribution<float> normal;
  auto values = std::make_shared<std::vector<float>>(std::size_t(points) * 512);
  for (auto& v : *values) v = normal(rng);
  return {[values, points] {
            openblas_set_num_threads(2);  // standalone use: the Gram product on both cores
            topo::persistence_h0(values->data(), points, 512);
            openblas_set_num_threads(1);
          },
          {}};
}

Workload augment_workload(const std::filesystem::path& checkpoint) {
  const auto out = std::filesystem::temp_directory_path() / ("glidr-bench-augment-" + std::to_string(::getpid()));
  std::filesystem::create_directories(out);
  augment::AugmentOptions options;
  options.threads = 2;
  auto augmenter = std::make_shared<augment::Augmenter>(checkpoint, options);
  const auto scan_path = kitti_sample_scan();
  // The folder goes when the last copy of the workload does.
  auto folder = std::shared_ptr<void>(nullptr, [out](void*) { std::filesystem::remove_all(out); });
  return {[augmenter, scan_path, out, folder] {
            const auto scan = data::read_bin(scan_path);
            const auto a = augmenter->raw_scan(scan);
            data::write_bin(out / "000000.bin", a.points);
            data::write_labels(out / "000000.label", a.mask.labels);
          },
          {}};
}

Workload emd_workload(int beam_stride) {
  auto image = data::ImageOptions::sparse();
  image.beam_stride = beam_stride;
  const auto sparse = data::sparse_scan(data::read_bin(kitti_sample_scan()), image);
  auto a = std::make_shared<Points3f>(), b = std::make_shared<Points3f>();
  for (const auto& p : sparse) a->emplace_back(p.x, p.y, p.z);
  *b = *a;
  std::mt19937 rng(5);
  std::normal_distribution<float> jitter(0.f, 0.3f);
  std::shuffle(b->begin(), b->end(), rng);
  for (auto& p : *b) p += Eigen::Vector3f{jitter(rng), jitter(rng), jitter(rng)};  // braces: drawn in order
  auto result = std::make_shared<metrics::EmdResult>();
  Workload w{[a, b, result] { *result = metrics::emd(*a, *b); }, {}};
  w.run();
  w.facts["points"] = a->size();
  w.facts["certified_gap"] = (result->cost - result->lower_bound) / result->cost;
  return w;
}

nlohmann::json model_figures(int repeats) {
  nlohmann::json figures;
  const model::ComputeThreads threads(2);
  torch::manual_seed(0);
  model::NetOptions options;
  model::Generator net(options);
  net.module()->eval();
  {
    std::cerr << "bench: infer_ms ...\n";
    const int infer_repeats = 3 * repeats;  // ~50 ms each: a steadier median for little time
    const auto infer = infer_workload(net, false);
    figures["infer_ms"] = median_ms(infer.run, infer_repeats);
    figures["infer_gflop"] = infer.facts["gflop"];              // all 2,048 nodes
    figures["infer_valid_nodes"] = infer.facts["valid_nodes"];  // the ones inference runs
    const double floor = sgemm_ms(infer.facts["gflop"].get<double>() * 1e9, infer_repeats);
    figures["infer_floor_ratio"] = figures["infer_ms"].get<double>() / floor;
    const double all_valid = median_ms(infer_workload(net, true).run, infer_repeats);
    figures["infer_all_valid_ms"] = all_valid;  // a scan with a return in every pixel
    figures["infer_all_valid_floor_ratio"] = all_valid / floor;
    // The kernels OpenBLAS chose for this CPU (OPENBLAS_CORETYPE overrides it): the floor's speed.
    figures["blas_core"] = openblas_get_corename();
  }
  {  // The same network behind the whole augmentation path.
    const auto checkpoint =
        std::filesystem::temp_directory_path() / ("glidr-bench-" + std::to_string(::getpid()) + ".pt");
    model::CheckpointMeta meta;
    meta.config = {{"net", model::to_json(options)}};
    model::save_checkpoint(checkpoint, net, nullptr, meta);
    std::cerr << "bench: augment_ms ...\n";
    figures["augment_ms"] = median_ms(augment_workload(checkpoint).run, repeats);
    std::filesystem::remove(checkpoint);
  }
  // What a user calls, glidr.Augmenter().augment(points): the shipped default model (random weights
  // cost more outside the network, 1-4 ms, for reasons not yet understood).
  std::cerr << "bench: py_augment_overhead_ms ...\n";
  figures["py_augment_overhead_ms"] =
      python_overhead_ms(augment::default_model(), 4 * repeats);  // a small difference of noisy times
  std::cerr << "bench: emd_ms ...\n";
  const auto emd = emd_workload();
  figures["emd_ms"] = median_ms(emd.run, std::max(3, repeats / 2));
  figures["emd_points"] = emd.facts["points"];
  figures["emd_certified_gap"] = emd.facts["certified_gap"];
  std::cerr << "bench: emd_dense_ms ...\n";
  const auto emd_dense = emd_workload(1);
  figures["emd_dense_ms"] = median_ms(emd_dense.run, 3);
  figures["emd_dense_points"] = emd_dense.facts["points"];
  std::cerr << "bench: h0_ms ...\n";
  figures["h0_ms"] = median_ms(h0_workload().run, repeats);
  for (const auto& [name, topology] : {std::pair{"train_scans_per_s", model::Topology::Paper},
                                       {"train_scans_per_s_matched", model::Topology::Matched}}) {
    std::cerr << "bench: " << name << " ...\n";
    const auto train = train_workload(net, topology, 8);
    figures[name] = train.facts["scans"].get<double>() / (median_ms(train.run, std::max(5, repeats / 2)) / 1000.0);
  }
  {
    std::cerr << "bench: train_dslr_scans_per_s ...\n";
    const auto train = dslr_train_workload(8);
    figures["train_dslr_scans_per_s"] =
        train.facts["scans"].get<double>() / (median_ms(train.run, std::max(5, repeats / 2)) / 1000.0);
  }
  {  // The dense setting (issue 20): 64 x 128, 8,192 nodes, a fresh network of the same seed.
    torch::manual_seed(0);
    model::NetOptions dense_options;
    dense_options.height = 64;
    model::Generator dense(dense_options);
    dense.module()->eval();
    std::cerr << "bench: infer_dense_ms ...\n";
    const auto infer = infer_workload(dense, false);
    figures["infer_dense_ms"] = median_ms(infer.run, repeats);
    figures["infer_dense_valid_nodes"] = infer.facts["valid_nodes"];
    figures["infer_dense_floor_ratio"] =
        figures["infer_dense_ms"].get<double>() / sgemm_ms(infer.facts["gflop"].get<double>() * 1e9, repeats);
    // The paper's terms (the figure: two exact H0s of 512-d and 128-d 6,454-point sets a
    // scan) and the term that the topology ablation ships (authors-code, a 4 x 4 level set).
    for (const auto& [name, topology] : {std::pair{"train_dense_scans_per_s", model::Topology::Paper},
                                         {"train_dense_scans_per_s_authors_code", model::Topology::AuthorsCode}}) {
      std::cerr << "bench: " << name << " ...\n";
      const auto train = train_workload(dense, topology, 4);
      figures[name] = 4.0 / (median_ms(train.run, 3) / 1000.0);
    }
  }
  return figures;
}

}  // namespace glidr::bench
