// glidr slam-eval: odometry on dense static, dynamic sparse, segmented-out sparse and augmented
// sparse versions of simulated sequences; the paper's ATE and RPE tables.
#include <iostream>

#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "eval/slam_eval.hpp"

namespace glidr::cli {
namespace {

/// "a,b,,c" -> {a, b, c}.
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    if (end > start) items.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return items;
}

}  // namespace

void register_slam_eval(CLI::App& app) {
  auto* cmd = app.add_subcommand("slam-eval", "Odometry on static, dynamic, segmented-out and augmented sequences (ATE/RPE tables)");
  struct Flags {
    std::string data, sequences, models, json, slam_points = "output,masked,hybrid";
  };
  auto flags = std::make_shared<Flags>();
  auto options = std::make_shared<eval::SlamEvalOptions>();
  cmd->add_option("--data", flags->data, "A simulator output (sequences/XX with labels, static twins and poses)")->required();
  cmd->add_option("--sequences", flags->sequences, "Sequence ids, comma separated (e.g. 10,11)")->required();
  cmd->add_option("--model", flags->models, "Augmentation models: CHECKPOINT or NAME=CHECKPOINT[,NAME=CHECKPOINT...]");
  cmd->add_option("--max-frames", options->max_frames, "Only the first N frames of each sequence (0: all)")->capture_default_str();
  cmd->add_option("--threads", options->threads, "Threads (0: all cores)")->capture_default_str();
  cmd->add_option("--png", options->png_dir, "Folder for one trajectory picture per sequence");
  cmd->add_option("--slam-points", flags->slam_points, "The SLAM inputs of each model, comma separated (output, masked, hybrid)")
      ->capture_default_str();
  cmd->add_option("--json", flags->json, "Also write the results as JSON to this file");
  cmd->callback([=] {
    eval::SlamEvalOptions o = *options;
    if (!flags->json.empty()) check_output_target(flags->json);
    o.root = flags->data;
    o.sequences = split_list(flags->sequences);
    o.slam_points.clear();
    try {
      for (const auto& name : split_list(flags->slam_points)) o.slam_points.push_back(augment::parse_slam_points(name));
    } catch (const Error& e) {
      throw CLI::ValidationError("--slam-points", e.what());
    }
    if (o.slam_points.empty()) throw CLI::ValidationError("--slam-points", "needs at least one input");
    if (o.sequences.empty()) throw CLI::ValidationError("--sequences", "needs at least one sequence id");
    const std::string models = flags->models.empty() || flags->models.find('=') != std::string::npos ? flags->models
                                                                                                     : "glidr=" + flags->models;
    try {
      o.models = eval::parse_model_list(models);
    } catch (const Error& e) {
      throw CLI::ValidationError(e.what());
    }
    const auto result = eval::slam_evaluate(o);
    if (!flags->json.empty()) write_text_atomically(flags->json, eval::to_json(result).dump(2) + "\n");
    std::cout << eval::to_markdown(result, o);
  });
}

}  // namespace glidr::cli
