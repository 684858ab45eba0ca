// glidr convert: between .bin and .pcd scans, (3, H, W) range-image .npy arrays and .ply clouds, and
// between sequence folders and ROS bags of PointCloud2.
#include <cmath>
#include <iostream>

#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pcd.hpp"
#include "data/ply.hpp"
#include "image_options.hpp"
#include "ros_io/bag.hpp"
#include "ros_io/convert.hpp"

namespace glidr::cli {
namespace {

/// Points of a .bin, .pcd, .ply or (3, H, W) xyz .npy file.
Scan load_points(const std::filesystem::path& path) {
  const auto ext = path.extension();
  if (data::is_scan_extension(ext)) return data::read_scan(path);
  if (ext == ".ply") return data::read_ply(path);
  if (ext == ".npy") {
    const auto array = data::read_npy(path);
    if (array.dtype != data::DType::Float32 && array.dtype != data::DType::Float64) {
      fail(path, "expected float32 or float64 coordinates, found " + data::dtype_name(array.dtype));
    }
    if (array.shape.size() != 3 || array.shape[0] != 3) {
      fail(path, "expected a (3, H, W) x, y, z range image, found " + array.shape_string());
    }
    const auto xyz = array.to_float32();
    return data::back_project(data::from_xyz_chw(xyz.data(), int(array.shape[1]), int(array.shape[2])));
  }
  fail(path, "unknown input type (expected .bin, .pcd, .npy, .ply, a sequence folder or a .bag)");
}

}  // namespace

void register_convert(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "convert",
      "Convert between .bin/.pcd scans, (3, H, W) range-image .npy, .ply, and sequence folders and ROS bags");
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto image = std::make_shared<ImageFlags>();
  auto bag = std::make_shared<ros_io::BagOptions>();
  cmd->add_option(
         "--in", *in,
         "Input: a scan (.bin, .pcd, .npy or .ply), a sequence folder (to a bag) or a .bag (to a sequence folder)")
      ->required();
  cmd->add_option("--out", *out,
                  "Output (.bin, .pcd, .npy, .ply; a .bag from a sequence; a folder from a bag); .npy output projects "
                  "with the flags below")
      ->required();
  cmd->add_option("--topic", bag->topic,
                  std::string("A bag's PointCloud2 topic: written (default ") + ros_io::kDefaultTopic +
                      ") or read (default: its only one)");
  cmd->add_option("--frame-id", bag->frame_id,
                  std::string("The written bag's frame (default ") + ros_io::kDefaultFrame + ")");
  add_image_flags(cmd, image);
  cmd->callback([=] {
    const std::filesystem::path in_path(*in), out_path(*out);
    const auto ext = out_path.extension();
    std::error_code ec;
    const bool from_sequence = std::filesystem::is_directory(in_path, ec);
    if (from_sequence || ros_io::is_bag(in_path)) {
      if (from_sequence && !ros_io::is_bag(out_path))
        throw CLI::ValidationError("--out", "a sequence folder converts to a .bag");
      if (ros_io::is_bag(in_path) && (ros_io::is_bag(out_path) || !ext.empty())) {
        throw CLI::ValidationError("--out", "a bag converts to a sequence folder (a path without an extension)");
      }
      if (ros_io::is_bag(in_path) && !bag->frame_id.empty())
        throw CLI::ValidationError("--frame-id", "is for a bag written, not read");
      if (from_sequence) check_output_target(out_path);
      const std::size_t n = from_sequence ? ros_io::sequence_to_bag(in_path, out_path, *bag)
                                          : ros_io::bag_to_sequence(in_path, out_path, *bag);
      std::cout << "wrote " << *out << " (" << n << " scans from " << *in << ")\n";
      return;
    }
    if (!bag->topic.empty() || !bag->frame_id.empty()) throw CLI::ValidationError("--topic/--frame-id", "are for bags");
    if (ext != ".bin" && ext != ".pcd" && ext != ".npy" && ext != ".ply") {
      throw CLI::ValidationError("--out",
                                 "unknown output type '" + ext.string() + "' (expected .bin, .pcd, .npy or .ply)");
    }
    const data::ImageOptions options = image->resolve();
    const Scan loaded = load_points(*in);
    if (loaded.empty()) fail(*in, "no points (an empty scan, or an image without a return)");
    Scan points;  // the finite ones: a NaN or Inf coordinate is no point
    for (const auto& p : loaded)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.intensity))
        points.push_back(p);
    if (points.empty()) fail(*in, "no finite point (all " + std::to_string(loaded.size()) + " are NaN or Inf)");
    if (ext == ".bin") {
      data::write_bin(out_path, points);
    } else if (ext == ".pcd") {
      data::write_pcd(out_path, points);
    } else if (ext == ".ply") {
      data::write_ply(out_path, points);
    } else {
      const auto ri = naming(*in, [&] { return data::project_image(points, nullptr, options); }).image;
      data::write_npy(out_path, {3, std::size_t(ri.height), std::size_t(ri.width)}, data::to_xyz_chw(ri));
    }
    std::cout << "wrote " << *out << " (" << points.size() << " points from " << *in;
    if (points.size() < loaded.size()) std::cout << ", " << loaded.size() - points.size() << " non-finite dropped";
    std::cout << ")\n";
  });
}

}  // namespace glidr::cli
