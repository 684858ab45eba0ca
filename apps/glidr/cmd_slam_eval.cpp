// glidr slam-eval: odometry on dense static, dynamic sparse, segmented-out and moving-out sparse, and augmented
// sparse versions of simulated sequences (--data), or on the raw, sparse and augmented sparse
// scans of a real KITTI sequence with deskewing off and on (--kitti); the paper's ATE and RPE
// tables.
#include <iostream>

#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "eval/kitti_slam_eval.hpp"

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
  auto* cmd = app.add_subcommand("slam-eval",
                                 "Odometry on static, dynamic, segmented-out and augmented sequences (ATE/RPE tables)");
  struct Flags {
    std::string data, kitti, sequences, models, json, slam_points = "output,masked,hybrid", deskew = "off,on",
                                                      ground = "remove";
  };
  auto flags = std::make_shared<Flags>();
  auto options = std::make_shared<eval::SlamEvalOptions>();
  auto kitti = std::make_shared<eval::KittiSlamOptions>();
  auto* data =
      cmd->add_option("--data", flags->data, "A simulator output (sequences/XX with labels, static twins and poses)");
  auto* real = cmd->add_option(
      "--kitti", flags->kitti,
      "Or a real sequence folder (velodyne/, poses.txt, calib.txt) or a ROS bag of PointCloud2; without poses the "
      "reference is the dense scans' own odometry");
  data->excludes(real);
  cmd->add_option("--topic", kitti->topic, "With --kitti and a bag: its PointCloud2 topic (default: its only one)")
      ->excludes(data);
  cmd->add_option("--sequences", flags->sequences, "With --data: sequence ids, comma separated (e.g. 10,11)")
      ->excludes(real);
  cmd->add_option("--judge-from", kitti->judge_from,
                  "With --kitti: score from this frame on (KITTI 00's first poses are off)")
      ->capture_default_str()
      ->excludes(data);
  cmd->add_option(
         "--sensor", kitti->sensor,
         "With --kitti: the raw scans' profile, hdl64-rings (rows from the point order) or hdl64 (by elevation)")
      ->capture_default_str()
      ->check(CLI::IsMember({"hdl64-rings", "hdl64"}))
      ->excludes(data);
  cmd->add_option("--deskew", flags->deskew, "With --kitti: deskew settings, comma separated (off, on)")
      ->capture_default_str()
      ->excludes(data);
  cmd->add_option(
      "--model", flags->models,
      "Augmentation models: CHECKPOINT or NAME=CHECKPOINT[,NAME=CHECKPOINT...] (a checkpoint or an ensemble manifest)");
  cmd->add_option("--max-frames", options->max_frames, "Only the first N frames of each sequence (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", options->threads, "Threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--png", options->png_dir, "Folder for one trajectory picture per sequence");
  cmd->add_option(
         "--kernel-scale-factor", options->odometry.kernel_scale_factor,
         "Odometry's Geman-McClure kernel scale, times sigma (large: plain least squares within the 3 sigma gate)")
      ->capture_default_str();
  cmd->add_option("--guard-margin", options->odometry.guard_margin,
                  "The guarded input: how much farther (m) the masked points' registration must travel to overrule "
                  "that of every input point")
      ->capture_default_str();
  cmd->add_option("--guard-min-constraint", options->odometry.guard_min_constraint,
                  "The guarded input: how much (0 to 1) the masked points must pin the motion between the two "
                  "registrations for theirs to overrule (0: no such test)")
      ->capture_default_str();
  cmd->add_option("--confirm-sigmas", options->odometry.confirm_sigmas,
                  "The confirmed input: how near (sigmas of the odometry's threshold) a dynamic point must land "
                  "on the map at the masked points' pose to count as static")
      ->capture_default_str();
  cmd->add_option("--ground", flags->ground, "With --data: remove (every method's scans lose their ground) or keep")
      ->capture_default_str()
      ->check(CLI::IsMember({"remove", "keep"}))
      ->excludes(real);
  cmd->add_option("--slam-points", flags->slam_points,
                  "The SLAM inputs of each model, comma separated (output, masked, hybrid, and the experimental "
                  "guarded: every input point, the masked points' registration taken where it travels farther and they "
                  "pin the motion; confirmed: the masked points and the dynamic ones the map confirms)")
      ->capture_default_str();
  cmd->add_option("--json", flags->json, "Also write the results as JSON to this file");
  cmd->callback([=] {
    if (flags->data.empty() == flags->kitti.empty()) throw CLI::ValidationError("slam-eval", "needs --data or --kitti");
    try {
      options->odometry.validate();
    } catch (const Error& e) {
      const std::string what = e.what();
      const char* flag = what.find("guard_margin") != std::string::npos           ? "--guard-margin"
                         : what.find("guard_min_constraint") != std::string::npos ? "--guard-min-constraint"
                         : what.find("confirm_sigmas") != std::string::npos       ? "--confirm-sigmas"
                                                                                  : "--kernel-scale-factor";
      throw CLI::ValidationError(flag, what);
    }
    kitti->odometry.kernel_scale_factor = options->odometry.kernel_scale_factor;
    kitti->odometry.guard_margin = options->odometry.guard_margin;
    kitti->odometry.guard_min_constraint = options->odometry.guard_min_constraint;
    kitti->odometry.confirm_sigmas = options->odometry.confirm_sigmas;
    if (!flags->json.empty()) check_output_target(flags->json);
    options->remove_ground = flags->ground == "remove";
    std::vector<augment::SlamPoints> inputs;
    try {
      for (const auto& name : split_list(flags->slam_points)) inputs.push_back(augment::parse_slam_points(name));
    } catch (const Error& e) {
      throw CLI::ValidationError("--slam-points", e.what());
    }
    if (inputs.empty()) throw CLI::ValidationError("--slam-points", "needs at least one input");
    const std::string models = flags->models.empty() || flags->models.find('=') != std::string::npos
                                   ? flags->models
                                   : "glidr=" + flags->models;
    std::vector<eval::ModelSpec> specs;
    try {
      specs = eval::parse_model_list(models);
    } catch (const Error& e) {
      throw CLI::ValidationError(e.what());
    }
    eval::SlamResult result;
    std::vector<std::string> methods;
    if (!flags->kitti.empty()) {
      eval::KittiSlamOptions o = *kitti;
      o.sequence = flags->kitti;
      if (!o.topic.empty() && o.sequence.extension() != ".bag") throw CLI::ValidationError("--topic", "is for a bag");
      o.models = specs;
      o.slam_points = inputs;
      o.max_frames = options->max_frames;
      o.threads = options->threads;
      o.png_dir = options->png_dir;
      o.deskew.clear();
      for (const auto& setting : split_list(flags->deskew)) {
        if (setting != "off" && setting != "on")
          throw CLI::ValidationError("--deskew", "'" + setting + "' is neither off nor on");
        o.deskew.push_back(setting == "on");
      }
      if (o.deskew.empty()) throw CLI::ValidationError("--deskew", "needs off, on or both");
      result = eval::kitti_slam_evaluate(o);
      methods = eval::kitti_slam_methods(o);
    } else {
      eval::SlamEvalOptions o = *options;
      o.root = flags->data;
      o.sequences = split_list(flags->sequences);
      if (o.sequences.empty()) throw CLI::ValidationError("--sequences", "needs at least one sequence id");
      o.models = specs;
      o.slam_points = inputs;
      result = eval::slam_evaluate(o);
      methods = eval::slam_methods(o);
    }
    if (!flags->json.empty()) write_text_atomically(flags->json, eval::to_json(result).dump(2) + "\n");
    std::cout << eval::to_markdown(result, methods);
  });
}

}  // namespace glidr::cli
