// The trainer: pair loading and sparsification, the learning-rate schedule, resuming with
// identical results, and bad runs.
#include <torch/torch.h>

#include <array>
#include <limits>

#include "data/npy.hpp"
#include "model/checkpoint.hpp"
#include "sim/simulate.hpp"
#include "test_util.hpp"
#include "train/diagnose.hpp"
#include "train/pair_tensors.hpp"
#include "train/train_fixtures.hpp"
#include "train/trainer.hpp"

namespace glidr::train {
namespace {

TEST(Train, CosineScheduleRunsFromLrToTheFloor) {
  EXPECT_DOUBLE_EQ(cosine_lr(1e-3, 1e-5, 0, 10), 1e-3);
  EXPECT_NEAR(cosine_lr(1e-3, 1e-5, 5, 10), 0.5 * (1e-3 + 1e-5), 1e-12);
  EXPECT_NEAR(cosine_lr(1e-3, 1e-5, 10, 10), 1e-5, 1e-12);
}

TEST(Train, PairsAreSparsifiedByBeamAndColumnStrides) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "train/dynamic");
  std::filesystem::create_directories(dir / "train/static");
  // One frame of 8 x 4 pixels whose x encodes the pixel: x = 100 row + col + 1.
  std::vector<float> xyz(3 * 8 * 4, 0.f);
  for (int row = 0; row < 8; ++row)
    for (int col = 0; col < 4; ++col) xyz[std::size_t(row * 4 + col)] = float(100 * row + col + 1);
  data::write_npy(dir / "train/dynamic/0.npy", {1, 3, 8, 4}, xyz);
  data::write_npy(dir / "train/static/0.npy", {1, 3, 8, 4}, xyz);
  const auto pairs = load_pairs(split_dir(dir.path(), "train"), 2, 2);
  ASSERT_EQ(pairs.dynamic_xyz.sizes(), (std::vector<std::int64_t>{1, 4, 3}));
  EXPECT_EQ(pairs.dynamic_xyz[0][0][0].item<float>(), 1.f);    // row 0, col 0
  EXPECT_EQ(pairs.dynamic_xyz[0][1][0].item<float>(), 3.f);    // row 0, col 2
  EXPECT_EQ(pairs.dynamic_xyz[0][2][0].item<float>(), 401.f);  // row 4, col 0
  EXPECT_TRUE(pairs.input_valid.all().item<bool>());
  EXPECT_TRUE(pairs.both_valid.all().item<bool>());
  EXPECT_ERROR_MENTIONS(load_pairs(dir / "train", 3, 2), "0.npy", "does not divide");
  EXPECT_ERROR_MENTIONS(split_dir(dir.path(), "val"), "no 'val' split");
}

void expect_resuming_gives_the_uninterrupted_model(TrainOptions config, const test::TempDir& dir) {
  const auto straight = train(config, false);
  ASSERT_EQ(straight.history.size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(dir / "run/best.pt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "run/losses.png"));
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(std::ifstream(dir / "run/losses.csv").rdbuf()), {}, '\n'), 3);
  const auto reference = weights(dir / "run/last.pt");

  config.out = dir / "interrupted";
  config.epochs = 1;
  train(config, false);  // stops after one epoch, as if killed during the second
  config.epochs = 2;
  const auto resumed = train(config, true);
  ASSERT_EQ(resumed.history.size(), 2u);
  EXPECT_EQ(resumed.history[1].train.total, straight.history[1].train.total);
  const auto after = weights(dir / "interrupted/last.pt");
  ASSERT_EQ(after.size(), reference.size());
  for (const auto& [name, tensor] : reference) EXPECT_TRUE(torch::equal(tensor, after.at(name))) << name;
}

TEST(Train, ResumingAfterAnEpochGivesTheSameModelAsAnUninterruptedRun) {
  test::TempDir dir;
  expect_resuming_gives_the_uninterrupted_model(tiny_config(dir), dir);
}

TEST(Train, ResumingAMatchedRunWithAutomaticWeightsGivesTheSameModel) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.loss.topology = model::Topology::Matched;
  config.lambda_auto = 0.2;
  config.bn_calibration = 4;  // and BatchNorm recalibrated before each validation
  expect_resuming_gives_the_uninterrupted_model(config, dir);
  // The weights computed at initialisation are the run's: resuming does not compute them again.
  const auto saved =
      TrainOptions::from_json(model::read_checkpoint_meta(dir / "interrupted/last.pt").config, "last.pt");
  const auto first = TrainOptions::from_json(model::read_checkpoint_meta(dir / "run/last.pt").config, "last.pt");
  EXPECT_GT(saved.loss.lambda_out, 0);
  EXPECT_EQ(saved.loss.lambda_out, first.loss.lambda_out);
  EXPECT_EQ(saved.loss.lambda_512, first.loss.lambda_512);
}

TEST(Train, ATopologicalAutoencoderWithAutomaticWeightResumesToTheSameModel) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.net.arch = "topoae";
  config.loss.topology = model::Topology::None;
  config.lambda_auto = 1.0;  // the signature loss's gradient as large as L1's at initialisation
  expect_resuming_gives_the_uninterrupted_model(config, dir);
  const auto saved =
      TrainOptions::from_json(model::read_checkpoint_meta(dir / "interrupted/last.pt").config, "last.pt");
  EXPECT_GT(saved.loss.lambda_latent, 0);
  EXPECT_NE(saved.loss.lambda_latent, 1.0);
  const auto history = model::read_checkpoint_meta(dir / "interrupted/last.pt").config.at("history");
  EXPECT_GT(history[0].at("train_topo_latent").get<double>(), 0);
}

TEST(Train, MovesResumesWithBothOptimisersToTheSameModel) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.net.arch = "moves";
  config.loss.topology = model::Topology::None;
  expect_resuming_gives_the_uninterrupted_model(config, dir);  // the discriminator's Adam state too
  const auto history = model::read_checkpoint_meta(dir / "interrupted/last.pt").config.at("history");
  EXPECT_GT(history[1].at("train_discriminator").get<double>(), 0);
  EXPECT_GT(history[1].at("train_contrastive").get<double>(), 0);
  EXPECT_DOUBLE_EQ(history[1].at("lr").get<double>(), 1e-4);
}

TEST(Train, LambdaAutoMakesEachTermsGradientTheGivenFractionOfL1s) {
  test::TempDir dir;
  const TrainOptions config = tiny_config(dir);
  const auto data = load_pairs(split_dir(config.data, "train"), config.net.height, config.net.width, 3);
  const float scale = config.net.scale;
  model::LossTarget target{data.static_xyz / scale, data.both_valid, data.input_valid, {}, {}, {}};
  const auto input = data.dynamic_xyz / scale;
  for (auto topology : {model::Topology::Paper, model::Topology::Matched, model::Topology::AuthorsCode}) {
    SCOPED_TRACE(model::topology_name(topology));
    torch::manual_seed(3);
    model::Generator net(config.net);
    model::LossOptions loss;
    loss.topology = topology;
    loss.lambda_128 = 0;  // a term switched off stays off
    std::vector<torch::Tensor> before;
    for (const auto& b : net.module()->buffers()) before.push_back(b.clone());
    auto_lambdas(net, input, target, loss, 0.3);
    EXPECT_EQ(loss.lambda_128, 0);
    const auto buffers = net.module()->buffers();
    for (std::size_t i = 0; i < buffers.size(); ++i) EXPECT_TRUE(torch::equal(buffers[i], before[i])) << "buffer " << i;
    // Recomputed independently: |grad (lambda T)| = 0.3 |grad L1| for each active term.
    net.module()->train();
    const auto t = model::loss_tensors(net.forward(input, target.input_valid), target, loss);
    auto norm = [&](const torch::Tensor& term) {
      net.module()->zero_grad();
      term.backward(torch::Tensor(), /*retain_graph=*/true);
      double sum = 0;
      for (const auto& p : net.module()->parameters())
        if (p.grad().defined()) sum += p.grad().pow(2).sum().item<double>();
      return std::sqrt(sum);
    };
    const double l1 = norm(t.l1);
    for (auto [term, lambda] : {std::pair{t.topo_out, loss.lambda_out}, {t.topo_512, loss.lambda_512}}) {
      ASSERT_TRUE(term.defined());
      EXPECT_GT(lambda, 0);
      EXPECT_NEAR(lambda * norm(term), 0.3 * l1, 1e-3 * l1);
    }
  }
}

TEST(Train, DiagnoseReportsTheTrainingFramesItRecalibratedOver) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.epochs = 1;
  train(config, false);
  DiagnoseOptions options;
  options.checkpoint = dir / "run/last.pt";
  options.val_frames = 2;
  options.rank_frames = 2;
  options.threads = 2;
  options.calibration_frames = 2;
  const auto two = diagnose(options);
  EXPECT_EQ(two.calibration_frames, 2);
  options.calibration_frames = 1000000;  // more than the set holds: all of them
  const auto all = diagnose(options);
  EXPECT_GT(all.calibration_frames, 2);
  EXPECT_LT(all.calibration_frames, 1000000);
  EXPECT_EQ(all.val_l1, two.val_l1);                        // the saved statistics: the same model
  EXPECT_NE(all.val_l1_calibrated, two.val_l1_calibrated);  // other frames, other statistics
  // What the outputs do: a spread of each, the two reference L1s, the return head's two rates.
  const auto& o = two.outputs;
  EXPECT_GT(o.target_spread, 0);
  EXPECT_GT(o.output_spread, 0);
  EXPECT_GT(o.identity_l1, 0);
  EXPECT_GT(o.mean_scan_l1, o.identity_l1);  // a dynamic scan is closer to its static twin than the mean
  for (double rate : {o.false_returns, o.missed_returns}) {
    EXPECT_GE(rate, 0);
    EXPECT_LE(rate, 1);
  }
}

TEST(Train, NodeSpreadIsEachNodesRmsDistanceFromItsMeanOverTheScansWithAReturn) {
  torch::manual_seed(9);
  const std::int64_t B = 5, N = 40;
  const auto xyz = torch::randn({B, N, 3}) * 3 + 1;
  auto valid = torch::rand({B, N}) > 0.4;
  valid.index_put_({torch::indexing::Slice(), 0}, false);   // a node no scan has: left out
  valid.index_put_({torch::indexing::Slice(1), 1}, false);  // a node one scan has: left out
  double sum = 0;
  int nodes = 0;
  for (std::int64_t n = 0; n < N; ++n) {  // the oracle: loops over each node's scans
    std::vector<std::array<double, 3>> points;
    for (std::int64_t b = 0; b < B; ++b)
      if (valid[b][n].item<bool>())
        points.push_back({xyz[b][n][0].item<double>(), xyz[b][n][1].item<double>(), xyz[b][n][2].item<double>()});
    if (points.size() < 2) continue;
    std::array<double, 3> mean{};
    for (const auto& p : points)
      for (int c = 0; c < 3; ++c) mean[c] += p[c] / double(points.size());
    double squared = 0;
    for (const auto& p : points)
      for (int c = 0; c < 3; ++c) squared += (p[c] - mean[c]) * (p[c] - mean[c]) / double(points.size());
    sum += std::sqrt(squared);
    ++nodes;
  }
  ASSERT_GT(nodes, 10);
  EXPECT_NEAR(node_spread(xyz, valid), sum / nodes, 1e-5);
  EXPECT_EQ(node_spread(xyz[0].unsqueeze(0).expand({B, N, 3}), valid), 0.0);  // the same scan every time
  EXPECT_EQ(node_spread(xyz, torch::zeros({B, N}, torch::kBool)), 0.0);
}

TEST(Train, TheBestCheckpointIsChosenOnValidationL1Alone) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.epochs = 3;
  const auto result = train(config, false);
  ASSERT_EQ(result.history.size(), 3u);
  const auto best = std::min_element(result.history.begin(), result.history.end(),
                                     [](const EpochRecord& a, const EpochRecord& b) { return a.val.l1 < b.val.l1; });
  EXPECT_EQ(result.best_epoch, best->epoch);
  EXPECT_EQ(result.best_val_l1, best->val.l1);
  EXPECT_EQ(model::read_checkpoint_meta(dir / "run/best.pt").epochs_done, best->epoch);
  // The topology terms are in the total, not in the choice.
  EXPECT_GT(best->val.total, best->val.l1);
}

TEST(Train, RefusesToOverwriteARunAndReportsCorruptCheckpoints) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.epochs = 1;
  train(config, false);
  EXPECT_ERROR_MENTIONS(train(config, false), "run", "already holds a run");
  test::write_bytes(dir / "run/last.pt", "garbage");
  EXPECT_ERROR_MENTIONS(train(config, true), "last.pt", "not a glidr checkpoint");
  config.out = dir / "other";
  config.net.width = 100;
  EXPECT_ERROR_MENTIONS(train(config, false), "does not divide");
}

TEST(Train, OptionsItsCheckpointsCouldNotHoldAreRefusedBeforeAnythingIsWritten) {
  // What config.json's reader refuses (and so --resume, eval and augment would) fails at once,
  // before the data is read or the run folder made; good options get as far as the data.
  test::TempDir dir;
  TrainOptions config;
  config.data = dir / "no-data";
  config.out = dir / "run";
  config.lr = std::numeric_limits<double>::quiet_NaN();
  EXPECT_ERROR_MENTIONS(train(config, false), "the training options", "lr must be");
  config.lr = 1e-3;
  config.net.k = 0;
  EXPECT_ERROR_MENTIONS(train(config, false), "the training options", "k must be");
  config.net.k = 16;
  config.net.width = 100000;
  EXPECT_ERROR_MENTIONS(train(config, false), "the training options", "width must be");
  config.net.width = 128;
  EXPECT_ERROR_MENTIONS(train(config, false), "no-data");
  EXPECT_FALSE(std::filesystem::exists(dir / "run"));
}

TEST(Train, AKilledRunResumesToTheCheckpointOfAnUninterruptedOne) {
  test::TempDir dir;
  tiny_config(dir);  // the data set
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{"train",
                                    "--data",
                                    (dir / "data").string(),
                                    "--out",
                                    (dir / out).string(),
                                    "--epochs",
                                    "3",
                                    "--batch",
                                    "2",
                                    "--k",
                                    "6",
                                    "--threads",
                                    "2",
                                    "--seed",
                                    "7"};
  };
  auto command = [&](const std::string& out) {
    std::string line;
    for (const auto& a : args(out)) line += a + " ";
    return line;
  };
  const auto straight = test::run_glidr(command("straight"), dir);  // with calibration and the return head
  ASSERT_EQ(straight.exit_code, 0) << straight.err;
  // SIGKILL one batch into epoch 2, then --resume.
  ASSERT_TRUE(kill_train_at(args("killed"), "epoch 2/3  1/")) << "the run was not killed mid-epoch";
  EXPECT_EQ(model::read_checkpoint_meta(dir / "killed/last.pt").epochs_done, 1);
  const auto resumed = test::run_glidr(command("killed") + "--resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;

  const auto reference = weights(dir / "straight/last.pt"), after = weights(dir / "killed/last.pt");
  ASSERT_EQ(after.size(), reference.size());
  for (const auto& [name, tensor] : reference) EXPECT_TRUE(torch::equal(tensor, after.at(name))) << name;
  EXPECT_EQ(model::read_checkpoint_meta(dir / "killed/last.pt").rng_state,
            model::read_checkpoint_meta(dir / "straight/last.pt").rng_state);
  // Every epoch's losses, without its timing columns (seconds, scans_per_s).
  auto losses = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::vector<std::string> rows;
    for (std::string row; std::getline(in, row);) {
      std::vector<std::string> cells;
      std::stringstream cut(row);
      for (std::string cell; std::getline(cut, cell, ',');) cells.push_back(cell);
      if (cells.size() > 3) cells.erase(cells.begin() + 2, cells.begin() + 4);
      rows.push_back(::testing::PrintToString(cells));
    }
    return rows;
  };
  EXPECT_EQ(losses(dir / "killed/losses.csv"), losses(dir / "straight/losses.csv"));
  EXPECT_EQ(losses(dir / "killed/losses.csv").size(), 4u);
  for (const auto& entry : std::filesystem::directory_iterator(dir / "killed"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace glidr::train
