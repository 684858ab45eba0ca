// glidr convert: between .bin scans, (3, H, W) range-image .npy arrays and .ply clouds.
#include <cmath>
#include <iostream>

#include "commands.hpp"
#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/ply.hpp"
#include "image_options.hpp"

namespace glidr::cli {
namespace {

/// Points of a .bin, .ply or (3, H, W) xyz .npy file.
Scan load_points(const std::filesystem::path& path) {
  const auto ext = path.extension();
  if (ext == ".bin") return data::read_bin(path);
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
  fail(path, "unknown input type (expected .bin, .npy or .ply)");
}

}  // namespace

void register_convert(CLI::App& app) {
  auto* cmd = app.add_subcommand("convert", "Convert between .bin scans, (3, H, W) range-image .npy and .ply");
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto image = std::make_shared<ImageFlags>();
  cmd->add_option("--in", *in, "Input (.bin, .npy or .ply)")->required();
  cmd->add_option("--out", *out, "Output (.bin, .npy or .ply); .npy output projects with the flags below")->required();
  add_image_flags(cmd, image);
  cmd->callback([=] {
    const std::filesystem::path out_path(*out);
    const auto ext = out_path.extension();
    if (ext != ".bin" && ext != ".npy" && ext != ".ply") {
      throw CLI::ValidationError("--out", "unknown output type '" + ext.string() + "' (expected .bin, .npy or .ply)");
    }
    const data::ImageOptions options = image->resolve();
    const Scan loaded = load_points(*in);
    if (loaded.empty()) fail(*in, "no points (an empty scan, or an image without a return)");
    Scan points;  // the finite ones: a NaN or Inf coordinate is no point
    for (const auto& p : loaded)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.intensity)) points.push_back(p);
    if (points.empty()) fail(*in, "no finite point (all " + std::to_string(loaded.size()) + " are NaN or Inf)");
    if (ext == ".bin") {
      data::write_bin(out_path, points);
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
