// glidr info PATH: what a .bin, .label, .npy, .ply or sequence folder holds.
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "data/describe.hpp"

namespace glidr::cli {
namespace {

void print_text(const nlohmann::json& info, const std::string& path) {
  std::cout << path << ": " << info["kind"].get<std::string>() << "\n";
  for (const auto& [key, value] : info.items()) {
    if (key == "kind" || key == "label_names") continue;
    if (key == "labels" && value.is_object()) {
      std::cout << "  labels:\n";
      for (const auto& [id, count] : value.items()) {
        std::cout << "    " << id << " " << info["label_names"][id].get<std::string>() << ": " << count << "\n";
      }
      continue;
    }
    std::cout << "  " << key << ": " << value.dump() << "\n";
  }
}

}  // namespace

void register_info(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("info", "Describe a .bin scan, .label file, .npy array, .ply cloud or sequence folder");
  auto path = std::make_shared<std::string>();
  auto labels = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  cmd->add_option("path", *path, "File or sequence folder")->required();
  cmd->add_option("--labels", *labels, "With a .bin: its .label file (adds the label histogram)");
  cmd->add_flag("--json", *as_json, "Print one JSON object");
  cmd->callback([=] {
    const auto info = data::describe(*path, *labels);
    if (*as_json)
      std::cout << info.dump() << "\n";
    else
      print_text(info, *path);
  });
}

}  // namespace glidr::cli
