// Evaluation on real data: pairs made by glidr_pairs from the three KITTI frames (objects moved
// into an empty sector), scored for the identity baseline and for the static target itself.
#include <gtest/gtest.h>

#include "augment/default_model.hpp"
#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "eval/slam_eval.hpp"
#include "pairs/generate.hpp"
#include "sim/simulate.hpp"
#include "test_util.hpp"

namespace glidr::eval {
namespace {

std::filesystem::path kitti_pairs(const test::TempDir& dir) {
  pairs::GenerateOptions g;
  g.in = test::kitti_sample().parent_path().parent_path();
  g.sequence = "00";
  g.out = dir / "pairs-data";
  g.split = "test";
  pairs::generate_pairs(g, [](const pairs::FrameReport&) {});
  return g.out / "pairs" / "test";
}

TEST(Eval, TargetScoresZeroAndIdentityDoesNot) {
  test::TempDir dir;
  EvalOptions options;
  options.split_dir = kitti_pairs(dir);
  options.with_target = true;
  options.threads = 2;
  const auto result = evaluate(options);
  ASSERT_EQ(result.size(), 1u);
  const auto& sparse = result.at("sparse");
  const auto& target = sparse.at("target");
  const auto& identity = sparse.at("identity");
  EXPECT_EQ(target.frames, 3);
  EXPECT_EQ(target.values.cd, 0.0);
  EXPECT_EQ(target.values.rmse, 0.0);
  EXPECT_NEAR(target.values.emd, 0.0, 1e-6);
  EXPECT_NEAR(target.values.jsd, 0.0, 1e-12);
  EXPECT_NEAR(target.values.mmd, 0.0, 1e-6);
  // The moved objects make the input differ from the target.
  EXPECT_GT(identity.values.cd, 1.0);
  EXPECT_GT(identity.values.rmse, 0.1);
  EXPECT_GT(identity.values.emd, 1.0);
  // Returning the input explains every input point: no mask. The perfect output finds most of
  // the moved objects and nothing else.
  EXPECT_EQ(identity.mask.true_positive + identity.mask.false_positive, 0);
  EXPECT_GT(target.mask.recall(), 0.5);
  EXPECT_GT(target.mask.precision(), 0.9);

  const auto json = to_json(result, options);
  EXPECT_EQ(json["variant"], "paper");
  EXPECT_TRUE(json["sparse"]["methods"]["identity"]["cd"].is_number());
  EXPECT_TRUE(json["sparse"]["methods"]["target"]["mask_iou"].is_number());
  const auto md = to_markdown(result, options);
  EXPECT_NE(md.find("| Method | CD sparse | JSD sparse | MMD sparse | RMSE sparse | EMD sparse |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| identity |"), std::string::npos);
}

TEST(DefaultModel, BeatsTheIdentityOnATownItNeverSaw) {
  // The first 24 frames of the test sequence of a town of seed 7 (the shipped model was trained on
  // seed 1's); on its whole test split the default lowers CD by a fifth and RMSE by 29 %.
  test::TempDir dir;
  sim::SimulateOptions sim;
  sim.preset = "town";
  sim.seed = 7;
  sim.splits = {"test"};
  sim.frames = 24;
  sim.out = dir / "town";
  sim::simulate(sim);
  EvalOptions options;
  options.split_dir = dir / "town" / "pairs" / "test";
  options.models = {{"default", augment::default_model()}};
  options.metrics.with_emd = false;
  options.threads = 2;
  const auto sparse = evaluate(options).at("sparse");
  const auto& model = sparse.at("default");
  const auto& identity = sparse.at("identity");
  EXPECT_EQ(model.frames, 24);
  EXPECT_LT(model.values.cd, 0.9 * identity.values.cd);
  EXPECT_LT(model.values.rmse, 0.8 * identity.values.rmse);
  EXPECT_GT(model.mask.iou(), 0.7);
  EXPECT_EQ(identity.mask.true_positive, 0);
}

TEST(Eval, AuthorsCodeVariantScoresTheWholeImage) {
  test::TempDir dir;
  EvalOptions options;
  options.split_dir = kitti_pairs(dir);
  options.metrics.variant = metrics::Variant::AuthorsCode;
  options.metrics.mmd_batch = 2;
  const auto identity = evaluate(options).at("sparse").at("identity");
  EXPECT_GT(identity.values.rmse, 0.0);
  EXPECT_GT(identity.values.jsd, 0.0);
  // Three scans in batches of two: the MMD averages two batches, each at most 2.
  EXPECT_GT(identity.values.mmd, 0.0);
  EXPECT_LE(identity.values.mmd, 2.0);
}

TEST(Eval, ModelListsAreParsedStrictly) {
  const auto models = parse_model_list("glidr=a.pt,graph=b.pt");
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(models[1].name, "graph");
  EXPECT_EQ(models[1].checkpoint, "b.pt");
  EXPECT_TRUE(parse_model_list("").empty());
  EXPECT_ERROR_MENTIONS(parse_model_list("glidr"), "NAME=CHECKPOINT");
  EXPECT_ERROR_MENTIONS(parse_model_list("a=x.pt,a=y.pt"), "used twice");
  EXPECT_ERROR_MENTIONS(parse_model_list("identity=x.pt"), "used twice");
}

TEST(Eval, AnEmptyOrMissingSplitFailsNamingIt) {
  test::TempDir dir;
  EvalOptions options;
  options.split_dir = dir / "nothing";
  EXPECT_ERROR_MENTIONS(evaluate(options), "nothing");
  options.split_dir = kitti_pairs(dir);
  options.models = {{"glidr", dir / "missing.pt"}};
  EXPECT_ERROR_MENTIONS(evaluate(options), "missing.pt");
}

TEST(SlamEval, DenseStaticOdometryStaysWithin5cmOver100SimulatedFramesWithOrWithoutTheGround) {
  test::TempDir dir;
  sim::SimulateOptions sim;
  sim.out = dir / "sim";
  sim.sequences = 1;
  sim.frames = 100;
  sim::simulate(sim);
  SlamEvalOptions options;
  options.root = sim.out;
  options.sequences = {"00"};
  options.png_dir = dir / "png";
  const auto result = slam_evaluate(options);
  const auto& methods = result.at("00");
  ASSERT_EQ(methods.size(), 4u);  // dense-static, dynamic, segmented-out, moving-out
  EXPECT_EQ(methods.at("dense-static").trajectory.frames, 100u);
  EXPECT_LT(methods.at("dense-static").trajectory.ate.rmse_m, 0.05);
  EXPECT_LT(methods.at("dense-static").trajectory.rpe.trans_rmse_m, 0.04);  // 0.032 on the undulating roads
  // The sparse versions (16 x 128) track too, worse than the dense upper bound.
  EXPECT_LT(methods.at("dynamic").trajectory.ate.rmse_m, 2.0);
  EXPECT_GT(methods.at("dynamic").trajectory.ate.rmse_m, methods.at("dense-static").trajectory.ate.rmse_m);
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "png/slam-00.png"));
  // Dense scans of a static scene sampled 10 times a second overlap closely; the sparse ones less.
  EXPECT_GT(methods.at("dense-static").rigidity_m, 0.0);
  EXPECT_LT(methods.at("dense-static").rigidity_m, methods.at("dynamic").rigidity_m);
  const auto md = to_markdown(result, slam_methods(options));
  EXPECT_NE(md.find("| segmented-out |"), std::string::npos) << md;
  EXPECT_NE(md.find("| moving-out |"), std::string::npos) << md;
  EXPECT_EQ(methods.at("moving-out").trajectory.frames, 100u);
  EXPECT_NE(md.find("Rigidity"), std::string::npos) << md;
  EXPECT_TRUE(to_json(result)["00"]["dynamic"].contains("rigidity"));
  // Every input had points in every frame; a method that had none in some is named with its count.
  EXPECT_EQ(to_json(result)["00"]["segmented-out"]["empty_frames"], 0);
  EXPECT_EQ(md.find("no point to register"), std::string::npos) << md;
  auto emptied = result;
  emptied["00"]["moving-out"].empty_frames = 3;
  EXPECT_NE(to_markdown(emptied, slam_methods(options)).find("constant-velocity guess: moving-out 00: 3."),
            std::string::npos);
  EXPECT_EQ(to_json(emptied)["00"]["moving-out"]["empty_frames"], 3);
  // The undulating roads (issue 16): the dense static scans register as well with their ground,
  // as real ones do (0.034 m ATE here; 2.6 m over 24 frames on the flat roads before).
  options.remove_ground = false;
  options.png_dir.clear();
  const auto kept = slam_evaluate(options);
  const auto& with_ground = kept.at("00").at("dense-static").trajectory;
  EXPECT_LT(with_ground.ate.rmse_m, 0.05);
  EXPECT_LT(with_ground.rpe.trans_rmse_m, 0.04);
}

TEST(SlamEval, MissingLabelsOrPosesFailNamingTheFile) {
  test::TempDir dir;
  SlamEvalOptions options;
  options.root = test::kitti_sample().parent_path().parent_path();
  options.sequences = {"07"};
  EXPECT_ERROR_MENTIONS(slam_evaluate(options), "07");
}

}  // namespace
}  // namespace glidr::eval
