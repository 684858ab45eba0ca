// glidr augment: a sparse, dynamic scan in; the augmented static scan and the static/dynamic mask
// of the input points out (paper, Sec. 4). Scans (.bin), range images (.npy) or a whole sequence.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "augment/default_model.hpp"
#include "augment/runner.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "image_options.hpp"

namespace glidr::cli {

void register_augment(CLI::App& app) {
  auto* cmd = app.add_subcommand("augment", "Augmented static scan and static/dynamic mask from a sparse dynamic scan");
  auto run = std::make_shared<augment::RunOptions>();
  auto options = std::make_shared<augment::AugmentOptions>();
  struct Flags {  // the names of the libraries' defaults
    std::string model, in, out, topic, slam_points, mask_support, mask_objects;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  flags->slam_points = augment::slam_points_name(run->slam_points);
  flags->mask_support = mask::input_support_name(options->mask.input_support);
  flags->mask_objects = mask::object_rule_name(options->mask.objects.rule);
  auto image = std::make_shared<ImageFlags>();
  image->sensor = options->image.sensor.name;  // the library's default: hdl64-rings
  cmd->add_option(
      "--model", flags->model,
      "Checkpoint, or an ensemble manifest (.json: {\"ensemble\": [checkpoints]}; default: $GLIDR_MODEL, else the "
      "shipped models/glidr-sparse-town/model.pt)");
  cmd->add_option(
         "--in", flags->in,
         "A scan (.bin or .pcd), range images (.npy, [N,]3,H,W xyz), a sequence folder, or a ROS bag of PointCloud2")
      ->required();
  cmd->add_option("--out", flags->out,
                  "Output folder (velodyne/, labels/, and ply/ npy/ png/ on request), or a .bag: /glidr/static (the "
                  "SLAM input) and "
                  "/glidr/mask (the input points with a uint32 label: 9 static, 251 dynamic), a message each per scan")
      ->required();
  cmd->add_option("--topic", flags->topic, "A bag's PointCloud2 topic (default: its only one)");
  cmd->add_flag("--png", run->png, "Bird's-eye pictures: input, augmented scan, mask (dynamic blue, static red)");
  cmd->add_flag("--ply", run->ply, "Also write the augmented scans as PLY");
  cmd->add_flag("--npy", run->npy, "Also write the augmented range images as .npy [3, h, w]");
  cmd->add_option("--tau", options->mask.tau, "Mask threshold: metres along the ray from the augmented static scan")
      ->capture_default_str();
  cmd->add_option("--mask-support", flags->mask_support,
                  "input: a raw point is dynamic only where the network's input is dynamic at a pixel it is compared "
                  "at (fewer false alarms on thin and porous structures the sparse input missed); none: wherever it "
                  "lies in front of the augmented static scan")
      ->capture_default_str();
  cmd->add_option(
         "--mask-objects", flags->mask_objects,
         "vote: each object of the non-ground points (voxel-connected) is dynamic as a whole if most of its "
         "points are and it is shaped like a road vehicle, else static; shape: every object shaped like a road "
         "vehicle and a metre tall is dynamic (no network; a baseline); none: each point's own test")
      ->capture_default_str();
  cmd->add_option("--mask-voxel", options->mask.objects.voxel,
                  "Metres: the voxels that join an object's points (for 64 beams; sparser scans need more)")
      ->capture_default_str();
  cmd->add_option("--threads", options->threads, "Threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-frames", run->max_frames, "Only the first N frames (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
         "--slam-points", flags->slam_points,
         "What velodyne/ and ply/ hold: masked (the input's static points; odometry does best with them), output "
         "(the network's augmented static scan) or hybrid (the masked points and the network's where the input is "
         "dynamic)")
      ->capture_default_str();
  cmd->add_flag("--json", flags->json, "Print the summary as JSON");
  add_image_flags(cmd, image);
  cmd->callback([=] {
    if (!(std::isfinite(options->mask.tau) && options->mask.tau > 0))
      throw CLI::ValidationError("--tau", "must be a finite number > 0");
    augment::AugmentOptions o = *options;
    try {
      o.mask.input_support = mask::input_support_from_name(flags->mask_support);
    } catch (const Error& e) {
      throw CLI::ValidationError("--mask-support", e.what());
    }
    try {
      o.mask.objects.voxel = mask::object_voxel(o.mask.objects.voxel, "--mask-voxel");
      o.mask.objects.rule = mask::object_rule_from_name(flags->mask_objects);
    } catch (const Error& e) {
      throw CLI::ValidationError("--mask-objects", e.what());
    }
    o.image = image->resolve();
    augment::RunOptions r = *run;
    r.in = flags->in;
    r.out = flags->out;
    r.topic = flags->topic;
    if (!r.topic.empty() && r.in.extension() != ".bag") throw CLI::ValidationError("--topic", "is for a bag input");
    try {
      r.slam_points = augment::parse_slam_points(flags->slam_points);
    } catch (const Error& e) {
      throw CLI::ValidationError("--slam-points", e.what());
    }
    augment::Augmenter augmenter(flags->model.empty() ? augment::default_model() : std::filesystem::path(flags->model),
                                 o);
    const auto totals = augment::run(augmenter, r);
    const auto j = augment::to_json(totals, r, o.mask.tau);
    if (flags->json) {
      std::cout << j.dump() << "\n";
      return;
    }
    std::printf("%zu frames: %zu points in, %zu augmented static points out, %zu dynamic (tau %.2f m)\n", totals.frames,
                totals.points_in, totals.points_out, totals.dynamic, double(o.mask.tau));
    std::printf("%.1f ms per frame (network %.1f ms); wrote %s\n", j["frame_ms"].get<double>(),
                j["infer_ms"].get<double>(), flags->out.c_str());
    if (!j["mask"].is_null()) {
      std::printf("mask against the labels: precision %.3f, recall %.3f, IoU %.3f\n", totals.quality.precision(),
                  totals.quality.recall(), totals.quality.iou());
    }
  });
}

}  // namespace glidr::cli
