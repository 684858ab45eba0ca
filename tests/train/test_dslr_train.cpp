// DSLR's staged training (train/trainer.hpp, model/dslr.hpp): its stages' optimisers and modules,
// resuming inside a stage and across a stage boundary, the best checkpoint taken from the last
// stage, and the configuration rules.
#include <torch/torch.h>

#include <fstream>

#include "model/dslr.hpp"
#include "train/train_fixtures.hpp"
#include "train/trainer.hpp"

namespace glidr::train {
namespace {

TrainOptions dslr_config(const test::TempDir& dir) {
  TrainOptions config = tiny_config(dir);
  config.net.arch = "dslr";
  config.loss.topology = model::Topology::None;
  config.epochs = 4;
  config.stage_epochs = {1, 1, 2};
  return config;
}

TEST(DslrTrain, DefaultStagesGiveASixthToTheDiscriminatorAndHalveTheRest) {
  EXPECT_EQ(model::dslr_stage_epochs(6), (std::vector<int>{2, 1, 3}));
  EXPECT_EQ(model::dslr_stage_epochs(3), (std::vector<int>{1, 1, 1}));
  EXPECT_EQ(model::dslr_stage_epochs(12), (std::vector<int>{5, 2, 5}));
  TrainOptions c;
  c.stage_epochs = {2, 1, 3};
  EXPECT_EQ(c.stage_of(0), 1);
  EXPECT_EQ(c.stage_of(2), 2);
  EXPECT_EQ(c.stage_of(5), 3);
  EXPECT_EQ(c.stage_of(9), 3);
}

TEST(DslrTrain, StagesTrainTheirModulesAndTheBestCheckpointIsTheLastStages) {
  test::TempDir dir;
  const auto result = train(dslr_config(dir), false);
  ASSERT_EQ(result.history.size(), 4u);
  EXPECT_EQ(result.history[0].train.adversarial, 0);  // stage 1: the autoencoder alone
  EXPECT_GT(result.history[1].train.adversarial, 0);  // stage 2: L_D
  EXPECT_GT(result.history[3].train.adversarial, 0);  // stage 3: the encoder's BCE
  EXPECT_DOUBLE_EQ(result.history[0].lr, 1e-3);       // the code's stages' Adam
  EXPECT_DOUBLE_EQ(result.history[1].lr, 6e-4);
  EXPECT_GE(result.best_epoch, 3);  // one of stage 3's epochs
  EXPECT_GE(model::read_checkpoint_meta(dir / "run/best.pt").epochs_done, 3);
  // Stage 3 trained E_d alone: E_s, G and D are as stage 2 left them, and E_d moved off E_s.
  TrainOptions two = dslr_config(dir);
  two.out = dir / "two";
  two.epochs = 3;
  two.stage_epochs = {1, 1, 1};
  train(two, false);
  const auto three_epochs = weights(dir / "two/last.pt"), four_epochs = weights(dir / "run/last.pt");
  for (const auto& [name, tensor] : four_epochs) {
    if (name.rfind("encoder_dynamic.", 0) == 0) continue;
    EXPECT_TRUE(torch::equal(tensor, three_epochs.at(name))) << name;
  }
  EXPECT_FALSE(torch::equal(four_epochs.at("encoder_dynamic.layers.0.weight"),
                            three_epochs.at("encoder_dynamic.layers.0.weight")));
  EXPECT_FALSE(torch::equal(four_epochs.at("encoder_dynamic.layers.0.weight"),
                            four_epochs.at("encoder_static.layers.0.weight")));
}

TEST(DslrTrain, RunsKilledAtTheStageBoundaryAndInsideAStageResumeToTheUninterruptedModel) {
  test::TempDir dir;
  tiny_config(dir);  // the data set
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{"train",
                                    "--data",
                                    (dir / "data").string(),
                                    "--out",
                                    (dir / out).string(),
                                    "--arch",
                                    "dslr",
                                    "--epochs",
                                    "4",
                                    "--stage-epochs",
                                    "1,1,2",
                                    "--batch",
                                    "3",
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
  const auto straight = test::run_glidr(command("straight"), dir);
  ASSERT_EQ(straight.exit_code, 0) << straight.err;
  // Killed in stage 3's first epoch (its last checkpoint the end of stage 2: a fresh optimiser and
  // E_d copied from E_s on resuming), then in its second (stage 3's saved optimiser state).
  ASSERT_TRUE(kill_train_at(args("killed"), "epoch 3/4  1/")) << "the run was not killed in epoch 3";
  EXPECT_EQ(model::read_checkpoint_meta(dir / "killed/last.pt").epochs_done, 2);
  auto resume_args = args("killed");
  resume_args.push_back("--resume");
  ASSERT_TRUE(kill_train_at(resume_args, "epoch 4/4  1/")) << "the resumed run was not killed in epoch 4";
  EXPECT_EQ(model::read_checkpoint_meta(dir / "killed/last.pt").epochs_done, 3);
  const auto resumed = test::run_glidr(command("killed") + "--resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const auto reference = weights(dir / "straight/last.pt"), after = weights(dir / "killed/last.pt");
  ASSERT_EQ(after.size(), reference.size());
  for (const auto& [name, tensor] : reference) EXPECT_TRUE(torch::equal(tensor, after.at(name))) << name;
  const auto saved = TrainOptions::from_json(model::read_checkpoint_meta(dir / "killed/last.pt").config, "last.pt");
  EXPECT_EQ(saved.stage_epochs, (std::vector<int>{1, 1, 2}));
  std::ifstream straight_csv(dir / "straight/losses.csv"), killed_csv(dir / "killed/losses.csv");
  std::string a, b;
  int rows = 0;
  while (std::getline(straight_csv, a) &&
         std::getline(killed_csv, b)) {  // the loss columns, after epoch, lr, seconds, scans/s
    auto losses = [](const std::string& row) {
      std::string rest = row;
      for (int i = 0; i < 4; ++i) rest = rest.substr(rest.find(',') + 1);
      return rest;
    };
    EXPECT_EQ(losses(a), losses(b)) << "row " << rows;
    ++rows;
  }
  EXPECT_EQ(rows, 5);
}

TEST(DslrTrain, RefusesStagesThatDoNotFitTheRun) {
  test::TempDir dir;
  TrainOptions config = dslr_config(dir);
  config.stage_epochs = {1, 1, 1};
  EXPECT_ERROR_MENTIONS(train(config, false), "1,1,1", "do not sum to --epochs 4");
  config.stage_epochs = {1, 1};
  EXPECT_ERROR_MENTIONS(train(config, false), "--arch dslr needs the epochs of its 3 stages");
  config.stage_epochs = {1, 1, 2};
  config.loss.topology = model::Topology::Paper;
  EXPECT_ERROR_MENTIONS(train(config, false), "no topology terms");
  config = tiny_config(dir);
  config.stage_epochs = {1, 1, 2};
  EXPECT_ERROR_MENTIONS(train(config, false), "for --arch dslr only");
  EXPECT_FALSE(std::filesystem::exists(dir / "run"));  // nothing written
  config = dslr_config(dir);
  config.epochs = 3;
  config.stage_epochs = {1, 1, 1};
  train(config, false);
  TrainOptions shorter = config;
  shorter.epochs = 2;  // resuming to fewer epochs than stages 1 and 2 need
  EXPECT_ERROR_MENTIONS(train(shorter, true), "leaves --arch dslr's stage 3 no epoch");
}

}  // namespace
}  // namespace glidr::train
