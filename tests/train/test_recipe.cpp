// Training recipes (train/recipe.hpp): each shipped model's recipe against the training config
// recorded in its own checkpoint, the default and the paper's recipe, flags over a recipe on the
// command line, and bad recipes.
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "model/checkpoint.hpp"
#include "test_util.hpp"
#include "train/recipe.hpp"
#include "train_fixtures.hpp"

namespace glidr::train {
namespace {

using nlohmann::json;

/// What a recipe decides: config.json less the run's own fields (data, recipe, ranks, stages).
json decided(json config) {
  for (const char* key : {"data", "recipe", "world_size", "stage_epochs", "history", "init"}) config.erase(key);
  return config;
}

TEST(Recipe, EachShippedModelsRecipeGivesTheConfigItsCheckpointRecords) {
  const auto models = std::filesystem::path(GLIDR_SOURCE_DIR) / "models";
  int checked = 0;
  for (const auto& name : recipe_names()) {
    if (name == "paper") continue;  // no shipped model; checked below
    const auto checkpoint = models / name / "model.pt";
    ASSERT_TRUE(std::filesystem::exists(checkpoint)) << "recipe " << name << " names no shipped model";
    const auto recorded = TrainOptions::from_json(model::read_checkpoint_meta(checkpoint).config, checkpoint);
    EXPECT_EQ(decided(recipe_options(read_recipe(name)).to_json()), decided(recorded.to_json())) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 5);
  for (const auto& entry : std::filesystem::directory_iterator(models)) {  // and every model has one
    const auto names = recipe_names();
    EXPECT_NE(std::find(names.begin(), names.end(), entry.path().filename().string()), names.end()) << entry.path();
  }
}

TEST(Recipe, TheDefaultIsTheShippedModelsAndPaperIsThePapers) {
  EXPECT_STREQ(kDefaultRecipe, "glidr-sparse-town");
  const auto shipped = recipe_options(read_recipe(kDefaultRecipe));
  EXPECT_EQ(shipped.recipe, "glidr-sparse-town");
  EXPECT_EQ(shipped.loss.topology, model::Topology::AuthorsCode);
  EXPECT_TRUE(shipped.net.residual);
  EXPECT_TRUE(shipped.net.return_head);
  EXPECT_EQ(shipped.epochs, 8);
  const auto paper = recipe_options(read_recipe("paper"));
  EXPECT_EQ(paper.loss.topology, model::Topology::Paper);
  EXPECT_FALSE(paper.net.residual);
  EXPECT_FALSE(paper.net.return_head);
  EXPECT_EQ(paper.max_train_frames, 0);
  // Overrides win over the recipe and name the flags in their errors.
  const auto overridden = recipe_options(read_recipe(kDefaultRecipe), {{"epochs", 2}, {"net", {{"k", 6}}}});
  EXPECT_EQ(overridden.epochs, 2);
  EXPECT_EQ(overridden.net.k, 6);
  EXPECT_TRUE(overridden.net.residual);
  EXPECT_ERROR_MENTIONS(recipe_options(read_recipe(kDefaultRecipe), {{"lr", -1}}), "the training flags", "lr must be");
}

TEST(Recipe, GlidrTrainStartsFromTheShippedRecipeAndTheFlagsGivenOverrideIt) {
  test::TempDir dir;
  (void)tiny_config(dir);  // the data set
  std::ofstream(dir / "mine.json")
      << R"({"about": "a test", "train": {"net": {"k": 6}, "loss": {"topology": "matched"}}})";
  const std::string common =
      "train --data " + (dir / "data").string() + " --epochs 1 --max-train 4 --max-val 2 --threads 2 --out ";
  const auto config = [&](const std::string& run) {
    std::ifstream in(dir / run / "config.json");
    return json::parse(in);
  };
  ASSERT_EQ(test::run_glidr(common + (dir / "shipped").string(), dir).exit_code, 0);
  const auto shipped = config("shipped");
  EXPECT_EQ(shipped.at("recipe"), "glidr-sparse-town");
  json expected = recipe_options(read_recipe(kDefaultRecipe)).to_json();
  expected["epochs"] = 1;  // the flags given
  expected["max_train_frames"] = 4;
  expected["max_val_frames"] = 2;
  EXPECT_EQ(decided(shipped), decided(expected));
  ASSERT_EQ(test::run_glidr(common + (dir / "paper").string() + " --recipe paper --k 6", dir).exit_code, 0);
  EXPECT_EQ(config("paper").at("recipe"), "paper");
  EXPECT_EQ(config("paper").at("loss").at("topology"), "paper");
  EXPECT_EQ(config("paper").at("net").at("residual"), false);
  EXPECT_EQ(config("paper").at("net").at("k"), 6);
  ASSERT_EQ(test::run_glidr(
                common + (dir / "mine").string() + " --recipe " + (dir / "mine.json").string() + " --topo none", dir)
                .exit_code,
            0);
  EXPECT_EQ(config("mine").at("recipe"), (dir / "mine.json").string());
  EXPECT_EQ(config("mine").at("loss").at("topology"), "none");  // the flag over the file
  EXPECT_EQ(config("mine").at("net").at("k"), 6);
  EXPECT_EQ(config("mine").at("epochs"), 1);
  // A resumed run without --epochs keeps its own.
  const auto resumed = test::run_glidr(
      "train --data " + (dir / "data").string() + " --out " + (dir / "mine").string() + " --resume --json", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("\"epochs\":1"), std::string::npos) << resumed.out;
}

TEST(Recipe, BadRecipesFailNamingTheFileAndTheProblem) {
  test::TempDir dir;
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  EXPECT_ERROR_MENTIONS(read_recipe("sparkle"), "'sparkle' is not one of", "glidr-sparse-town", "paper");
  EXPECT_ERROR_MENTIONS(read_recipe((dir / "absent.json").string()), "absent.json", "cannot read");
  EXPECT_ERROR_MENTIONS(read_recipe(write("cut.json", "{\"train\": {\"epochs\": ")), "cut.json", "not a JSON recipe");
  EXPECT_ERROR_MENTIONS(read_recipe(write("list.json", "[1, 2]")), "list.json", "\"train\" object");
  EXPECT_ERROR_MENTIONS(read_recipe(write("extra.json", "{\"train\": {}, \"notes\": 1}")), "extra.json", "\"notes\"");
  EXPECT_ERROR_MENTIONS(read_recipe(write("depth.json", "{\"train\": {\"net\": {\"depth\": 3}}}")), "depth.json",
                        "train/net/depth");
  EXPECT_ERROR_MENTIONS(read_recipe(write("flat.json", "{\"train\": {\"net\": 3}}")), "flat.json",
                        "train/net must be an object");
  EXPECT_ERROR_MENTIONS(read_recipe(write("data.json", "{\"train\": {\"data\": \"/x\"}}")), "data.json", "train/data");
  const auto negative = read_recipe(write("negative.json", "{\"train\": {\"epochs\": -3}}"));
  EXPECT_ERROR_MENTIONS(recipe_options(negative), "negative.json", "epochs must be");
  EXPECT_ERROR_MENTIONS(
      recipe_options(read_recipe(write("topo.json", "{\"train\": {\"loss\": {\"topology\": \"sparkle\"}}}"))),
      "topo.json");
}

}  // namespace
}  // namespace glidr::train
