#pragma once
// Training recipes: a small JSON file under recipes/ that names the training options differing
// from TrainOptions' defaults, {"about": "...", "train": {...}} with config.json's keys and
// nesting (net, loss). `glidr train` starts from the default recipe (the shipped model's), `--recipe
// NAME|FILE` from another, and the flags given override it; config.json records the recipe.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "train/train_config.hpp"

namespace glidr::train {

/// The recipe of the shipped default model, models/glidr-sparse-town.
inline constexpr const char* kDefaultRecipe = "glidr-sparse-town";

/// The shipped recipes' folder (the repository's recipes/).
std::filesystem::path recipes_dir();

/// The shipped recipes' names, sorted.
std::vector<std::string> recipe_names();

struct Recipe {
  std::string name;      // a shipped recipe's name, or the file it was read from
  nlohmann::json train;  // the options it sets, config.json's keys
};

/// A shipped recipe by name, or a recipe file (a path ending in .json). Throws one line naming the
/// file: missing, not JSON, no "train" object, or a key that config.json does not have.
Recipe read_recipe(const std::string& name_or_file);

/// TrainOptions' defaults with the recipe's options over them, then `overrides` (the same keys) over
/// those, read by config.json's own reader (its bounds; errors name the recipe, or "the training
/// flags" when there are overrides).
TrainOptions recipe_options(const Recipe& recipe, const nlohmann::json& overrides = nlohmann::json::object());

}  // namespace glidr::train
