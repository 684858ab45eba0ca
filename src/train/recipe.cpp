#include "train/recipe.hpp"

#include <algorithm>
#include <fstream>

#include "core/error.hpp"

namespace glidr::train {
namespace {

using nlohmann::json;

/// Throws naming `source` unless every key of `recipe` is one of `defaults` at the same place
/// (objects compared key by key; an array or a value takes any value of the same kind).
void check_keys(const json& recipe, const json& defaults, const std::string& where,
                const std::filesystem::path& source) {
  for (const auto& [key, value] : recipe.items()) {
    const std::string at = where + "/" + key;
    if (!defaults.contains(key)) fail(source, "a recipe key that training does not have: " + at);
    if (defaults.at(key).is_object()) {
      if (!value.is_object()) fail(source, "recipe key " + at + " must be an object");
      check_keys(value, defaults.at(key), at, source);
    }
  }
}

}  // namespace

std::filesystem::path recipes_dir() { return GLIDR_RECIPES_DIR; }

std::vector<std::string> recipe_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(recipes_dir(), ec))
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Recipe read_recipe(const std::string& name_or_file) {
  const bool file = std::filesystem::path(name_or_file).extension() == ".json";
  if (!file) {
    const auto names = recipe_names();
    if (std::find(names.begin(), names.end(), name_or_file) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw Error("recipe '" + name_or_file + "' is not one of " + list + " (or a .json file)");
    }
  }
  const std::filesystem::path path =
      file ? std::filesystem::path(name_or_file) : recipes_dir() / (name_or_file + ".json");
  std::ifstream in(path);
  if (!in) fail_io(path, "cannot read the recipe");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    fail(path, std::string("not a JSON recipe (") + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("train") || !j.at("train").is_object())
    fail(path, "a recipe needs a \"train\" object");
  for (const auto& [key, value] : j.items())
    if (key != "train" && key != "about") fail(path, "a recipe has \"about\" and \"train\", not \"" + key + "\"");
  for (const char* key : {"data", "recipe", "world_size"})
    if (j.at("train").contains(key)) fail(path, std::string("a recipe does not set train/") + key);
  check_keys(j.at("train"), TrainOptions{}.to_json(), "train", path);
  return {file ? path.string() : name_or_file, j.at("train")};
}

TrainOptions recipe_options(const Recipe& recipe, const json& overrides) {
  json options = TrainOptions{}.to_json();
  options.merge_patch(recipe.train);
  options.merge_patch(overrides);
  TrainOptions o = TrainOptions::from_json(options, overrides.empty() ? "recipe " + recipe.name : "the training flags");
  o.recipe = recipe.name;
  return o;
}

}  // namespace glidr::train
