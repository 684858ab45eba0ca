// The trainer: pair loading and sparsification, the learning-rate schedule, resuming with
// identical results, and bad runs.
#include <torch/torch.h>

#include "data/npy.hpp"
#include "model/checkpoint.hpp"
#include "sim/simulate.hpp"
#include "test_util.hpp"
#include "train/pair_tensors.hpp"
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
  EXPECT_TRUE(pairs.valid.all().item<bool>());
  EXPECT_ERROR_MENTIONS(load_pairs(dir / "train", 3, 2), "0.npy", "does not divide");
  EXPECT_ERROR_MENTIONS(split_dir(dir.path(), "val"), "no 'val' split");
}

/// A small simulated data set and a small network, so that training takes seconds.
TrainConfig tiny_config(const test::TempDir& dir) {
  if (!std::filesystem::exists(dir / "data/dataset.json")) {
    sim::SimulateOptions sim;
    sim.out = dir / "data";
    sim.sequences = 2;
    sim.frames = 6;
    sim::simulate(sim);
  }
  TrainConfig config;
  config.data = dir / "data";
  config.out = dir / "run";
  config.epochs = 2;
  config.batch = 3;
  config.threads = 2;
  config.seed = 7;
  config.net.widths = {8, 16, 16, 32};
  config.net.decoder = {16, 8, 8};
  config.net.k = 6;
  return config;
}

std::map<std::string, torch::Tensor> weights(const std::filesystem::path& checkpoint) {
  auto net = model::load_generator(checkpoint);
  std::map<std::string, torch::Tensor> out;
  for (const auto& item : net.module()->named_parameters()) out[item.key()] = item.value().clone();
  for (const auto& item : net.module()->named_buffers()) out[item.key()] = item.value().clone();
  return out;
}

TEST(Train, ResumingAfterAnEpochGivesTheSameModelAsAnUninterruptedRun) {
  test::TempDir dir;
  TrainConfig config = tiny_config(dir);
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
  EXPECT_EQ(resumed.history[1].train_total, straight.history[1].train_total);
  const auto after = weights(dir / "interrupted/last.pt");
  ASSERT_EQ(after.size(), reference.size());
  for (const auto& [name, tensor] : reference) EXPECT_TRUE(torch::equal(tensor, after.at(name))) << name;
}

TEST(Train, RefusesToOverwriteARunAndReportsCorruptCheckpoints) {
  test::TempDir dir;
  TrainConfig config = tiny_config(dir);
  config.epochs = 1;
  train(config, false);
  EXPECT_ERROR_MENTIONS(train(config, false), "run", "already holds a run");
  test::write_bytes(dir / "run/last.pt", "garbage");
  EXPECT_ERROR_MENTIONS(train(config, true), "last.pt", "corrupt or truncated");
  config.out = dir / "other";
  config.net.width = 100;
  EXPECT_ERROR_MENTIONS(train(config, false), "does not divide");
}

}  // namespace
}  // namespace glidr::train
