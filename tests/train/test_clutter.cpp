// Static clutter (train/clutter.hpp) and fine-tuning from a checkpoint (--init).
#include <torch/torch.h>

#include <cmath>
#include <numeric>
#include <utility>

#include "test_util.hpp"
#include "train/clutter.hpp"
#include "train/train_fixtures.hpp"
#include "train/trainer.hpp"

namespace glidr::train {
namespace {

constexpr int kHeight = 16, kWidth = 128;
constexpr float kScale = 50;
constexpr double kWall = 30;  // metres: every ray sees a cylindrical wall this far away, horizontally

/// Frames [B, N, 3] (normalised) of rays over 16 beams from -24.8 to +2 deg and 128 columns that
/// see the wall; in input and target alike but for a "car" (input 8 m closer, rows 10-13, columns
/// 40-47) and no-return pixels (row 0, columns 0-63). Every frame is the same.
struct Frames {
  torch::Tensor input, target, input_valid, target_valid;
};

Frames wall_frames(int batch) {
  auto target = torch::zeros({batch, kHeight * kWidth, 3});
  auto a = target.accessor<float, 3>();
  for (int b = 0; b < batch; ++b)
    for (int row = 0; row < kHeight; ++row)
      for (int col = 0; col < kWidth; ++col) {
        const double elevation = (2.0 - 26.8 * row / (kHeight - 1)) * M_PI / 180, azimuth = 2 * M_PI * col / kWidth;
        const double range = kWall / std::cos(elevation);
        const int p = row * kWidth + col;
        a[b][p][0] = float(range * std::cos(elevation) * std::cos(azimuth) / kScale);
        a[b][p][1] = float(range * std::cos(elevation) * std::sin(azimuth) / kScale);
        a[b][p][2] = float(range * std::sin(elevation) / kScale);
      }
  auto input = target.clone();
  for (int row = 10; row <= 13; ++row)
    for (int col = 40; col <= 47; ++col) {
      auto ray = input.select(1, row * kWidth + col);
      ray.mul_(1 - 8 / (kScale * ray.norm(2, 1, true)));
    }
  auto valid = torch::ones({batch, kHeight * kWidth}, torch::kBool);
  valid.slice(1, 0, kWidth / 2).fill_(false);
  return {input, target, valid, valid.clone()};
}

std::int64_t clutter(Frames& f, const std::vector<std::int64_t>& frames, int epoch, double per_frame = 12,
                     double poles = 0.5) {
  return add_static_clutter(f.input, f.target, f.input_valid, f.target_valid, torch::tensor(frames), epoch, kScale,
                            kHeight, kWidth, {per_frame, 3, poles});
}

TEST(StaticClutter, MovesOnlyStaticReturnsCloserAlongTheirRaysInInputAndTargetAlike) {
  Frames f = wall_frames(8);
  const Frames before{f.input.clone(), f.target.clone(), f.input_valid, f.target_valid};
  const auto replaced = clutter(f, {0, 1, 2, 3, 4, 5, 6, 7}, 0);
  const auto changed = (f.target != before.target).any(2);  // [B, N]
  ASSERT_GT(changed.sum().item<std::int64_t>(), 8 * 10) << "too few rays covered to test anything";
  EXPECT_GE(replaced, changed.sum().item<std::int64_t>());
  // Input and target agree where a structure stands; the car and the no-return pixels are untouched.
  EXPECT_TRUE(torch::equal(f.input.index({changed}), f.target.index({changed})));
  EXPECT_TRUE(torch::equal((f.input != before.input).any(2), changed));
  EXPECT_FALSE(changed.slice(1, 0, kWidth / 2).any().item<bool>());
  for (int row = 10; row <= 13; ++row)
    EXPECT_FALSE(changed.slice(1, row * kWidth + 40, row * kWidth + 48).any().item<bool>()) << row;
  // Along the same ray, at least the margin in front of the wall and in the structures' distances.
  const auto old_xyz = before.target.index({changed}) * kScale,
             new_xyz = f.target.index({changed}) * kScale;  // [M, 3] metres
  const auto old_range = old_xyz.norm(2, 1), new_range = new_xyz.norm(2, 1);
  EXPECT_LT((old_xyz / old_range.unsqueeze(1) - new_xyz / new_range.unsqueeze(1)).abs().max().item<float>(), 1e-5f);
  EXPECT_TRUE((new_range <= old_range - kClutterMargin + 1e-4).all().item<bool>());
  const auto horizontal = new_xyz.slice(1, 0, 2).norm(2, 1);
  EXPECT_GT(horizontal.min().item<float>(), 2.3f);
  EXPECT_LT(horizontal.max().item<float>(), float(kWall));
  // A pole's foot is below the ground, so the lowest beam meets some.
  EXPECT_TRUE(changed.slice(1, (kHeight - 1) * kWidth, kHeight * kWidth).any().item<bool>());
}

/// The widest spread (max - min) of the changed rays' horizontal distances within one column of
/// one frame, in metres, and how many columns were changed.
std::pair<double, int> widest_column_spread(const Frames& before, const Frames& after) {
  const auto changed = (after.target != before.target).any(2);
  const auto horizontal = (after.target * kScale).slice(2, 0, 2).norm(2, 2);  // [B, N]
  double widest = 0;
  int columns = 0;
  for (std::int64_t b = 0; b < changed.size(0); ++b)
    for (int col = 0; col < kWidth; ++col) {
      double lo = 1e9, hi = -1e9;
      for (int row = 0; row < kHeight; ++row)
        if (changed[b][row * kWidth + col].item<bool>()) {
          lo = std::min(lo, horizontal[b][row * kWidth + col].item<double>());
          hi = std::max(hi, horizontal[b][row * kWidth + col].item<double>());
        }
      if (hi >= lo) widest = std::max(widest, hi - lo), ++columns;
    }
  return {widest, columns};
}

TEST(StaticClutter, PolesStandUprightAtOneDistanceWhileBushesAreDeep) {
  // One structure a frame at most, so that two rarely share a column: a pole's rays lie at one
  // horizontal distance (3 cm noise), a bush's up to 0.8 m behind its front.
  const Frames before = wall_frames(16);
  Frames poles = wall_frames(16), bushes = wall_frames(16);
  std::vector<std::int64_t> frames(16);
  std::iota(frames.begin(), frames.end(), 0);
  clutter(poles, frames, 0, 1, 1.0);
  clutter(bushes, frames, 0, 1, 0.0);
  const auto [pole_spread, pole_columns] = widest_column_spread(before, poles);
  const auto [bush_spread, bush_columns] = widest_column_spread(before, bushes);
  ASSERT_GT(pole_columns, 5);
  ASSERT_GT(bush_columns, 5);
  EXPECT_LT(pole_spread, 0.25);
  EXPECT_GT(bush_spread, 0.3);
}

TEST(StaticClutter, EachFramesStructuresDependOnSeedEpochAndFrameAloneNotOnItsBatch) {
  Frames whole = wall_frames(4), first = wall_frames(2), second = wall_frames(2);
  clutter(whole, {10, 11, 12, 13}, 2);
  clutter(first, {10, 11}, 2);
  clutter(second, {12, 13}, 2);
  EXPECT_TRUE(torch::equal(whole.input, torch::cat({first.input, second.input})));
  EXPECT_TRUE(torch::equal(whole.target, torch::cat({first.target, second.target})));
  Frames next_epoch = wall_frames(4), other_frames = wall_frames(4);
  clutter(next_epoch, {10, 11, 12, 13}, 3);
  clutter(other_frames, {14, 15, 16, 17}, 2);
  EXPECT_FALSE(torch::equal(whole.target, next_epoch.target));
  EXPECT_FALSE(torch::equal(whole.target, other_frames.target));
  Frames none = wall_frames(4);
  EXPECT_EQ(clutter(none, {10, 11, 12, 13}, 2, 0), 0);
  EXPECT_TRUE(torch::equal(none.target, wall_frames(4).target));
  auto wrong = torch::zeros({4, 100, 3});
  EXPECT_ERROR_MENTIONS(add_static_clutter(wrong, wrong, none.input_valid, none.target_valid,
                                           torch::tensor({0, 1, 2, 3}), 0, kScale, kHeight, kWidth, {1, 0, 0.5}),
                        "static clutter", "[B, 2048, 3]");
  auto masks = torch::ones({4, 100}, torch::kBool);
  EXPECT_ERROR_MENTIONS(add_static_clutter(none.input, none.target, masks, masks, torch::tensor({0, 1, 2, 3}), 0,
                                           kScale, kHeight, kWidth, {1, 0, 0.5}),
                        "static clutter", "[B, 2048] masks");
}

TEST(StaticClutter, ARunWithClutterResumesToTheUninterruptedModel) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.static_clutter = 6;
  config.epochs = 2;
  const auto straight = train(config, false);
  config.out = dir / "interrupted";
  config.epochs = 1;
  train(config, false);
  config.epochs = 2;
  const auto resumed = train(config, true);
  EXPECT_EQ(resumed.history[1].train.total, straight.history[1].train.total);
  EXPECT_EQ(TrainOptions::from_json(model::read_checkpoint_meta(dir / "run/last.pt").config, "last.pt").static_clutter,
            6);
  // The clutter is in the training loss: the same run without it trains to other losses.
  config.static_clutter = 0;
  config.out = dir / "plain";
  EXPECT_NE(train(config, false).history[0].train.total, straight.history[0].train.total);
}

TEST(Init, AFineTuneStartsFromTheCheckpointsWeightsAndRefusesAnotherNetwork) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  config.epochs = 1;
  train(config, false);
  const auto start = weights(dir / "run/last.pt");
  // At a learning rate of 0 the fine-tune's parameters stay the checkpoint's (BatchNorm's running
  // statistics, buffers, move with the training frames).
  TrainOptions tune = config;
  tune.init = dir / "run/last.pt";
  tune.out = dir / "tune";
  tune.lr = tune.min_lr = 0;
  tune.seed = 8;  // another seed would start another network without --init
  train(tune, false);
  auto net = model::load_generator(dir / "tune/last.pt");
  for (const auto& p : net.module()->named_parameters())
    EXPECT_TRUE(torch::equal(p.value(), start.at(p.key()))) << p.key();
  EXPECT_EQ(TrainOptions::from_json(model::read_checkpoint_meta(dir / "tune/last.pt").config, "last.pt").init,
            std::filesystem::absolute(tune.init));
  // A checkpoint of another network, or none: one line naming it, and no run folder.
  tune.out = dir / "other";
  tune.net.k = 5;
  EXPECT_ERROR_MENTIONS(train(tune, false), "last.pt", "differs from the requested");
  tune.net.k = config.net.k;
  tune.init = dir / "missing.pt";
  EXPECT_ERROR_MENTIONS(train(tune, false), "missing.pt");
  EXPECT_FALSE(std::filesystem::exists(dir / "other"));
  tune.init = dir / "run/last.pt";
  tune.net.arch = "moves";
  EXPECT_ERROR_MENTIONS(train(tune, false), "--init is for --arch glidr and cnn");
}

TEST(Init, TheCommandRefusesInitWithResumeAndABadClutterRate) {
  test::TempDir dir;
  const std::vector<std::pair<std::string, std::string>> cases = {{"--static-clutter -1", "static_clutter must be"},
                                                                  {"--static-clutter nan", "static_clutter must be"},
                                                                  {"--clutter-poles 1.5", "clutter_poles must be"},
                                                                  {"--init x.pt --resume", "--resume continues one"}};
  for (const auto& [bad, message] : cases) {
    const auto run = test::run_glidr(
        "train --data " + (dir / "data").string() + " --out " + (dir / "run").string() + " " + bad, dir);
    EXPECT_NE(run.exit_code, 0) << bad;
    EXPECT_NE(run.err.find(message), std::string::npos) << bad << ": " << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "run")) << bad;
  }
}

}  // namespace
}  // namespace glidr::train
