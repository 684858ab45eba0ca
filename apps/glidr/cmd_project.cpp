// glidr project: a scan to a (3, H, W) float32 x, y, z range image (.npy), optionally a PNG.
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pcd.hpp"
#include "data/png.hpp"
#include "image_options.hpp"

namespace glidr::cli {

void register_project(CLI::App& app) {
  auto* cmd = app.add_subcommand("project", "Project a KITTI .bin scan to a (3, H, W) x, y, z range image .npy");
  struct Flags {
    std::string in, labels, out, png;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  auto image = std::make_shared<ImageFlags>();
  cmd->add_option("--in", flags->in, "Input scan (.bin or .pcd)")->required();
  cmd->add_option("--labels", flags->labels, "Its SemanticKITTI .label file (writes LABELS.npy beside --out)");
  cmd->add_option("--out", flags->out, "Output range image (.npy, float32 (3, H, W))")->required();
  cmd->add_option("--png", flags->png, "Also draw the range image as a PNG");
  cmd->add_flag("--json", flags->json, "Print the projection statistics as JSON");
  add_image_flags(cmd, image);
  cmd->callback([=] {
    const data::ImageOptions options = image->resolve();
    for (const auto& target : {flags->out, flags->png})  // before any is written: all or none
      if (!target.empty()) check_output_target(target);
    const Scan scan = data::read_scan(flags->in);
    std::vector<std::uint32_t> labels;
    if (!flags->labels.empty()) labels = data::read_labels(flags->labels, (long long)scan.size());
    const auto projection = naming(
        flags->in, [&] { return data::project_image(scan, flags->labels.empty() ? nullptr : &labels, options); });
    if (projection.stats.pixels_filled == 0) {
      fail(flags->in, scan.empty()
                          ? "empty scan (no points)"
                          : "no point of the scan falls in the image (" + std::to_string(projection.stats.nonfinite) +
                                " of " + std::to_string(scan.size()) + " points are NaN or Inf)");
    }
    const auto& ri = projection.image;
    const std::vector<std::size_t> shape = {3, std::size_t(ri.height), std::size_t(ri.width)};
    data::write_npy(flags->out, shape, data::to_xyz_chw(ri));
    if (!flags->labels.empty()) {
      auto label_path = std::filesystem::path(flags->out);
      label_path.replace_extension(".labels.npy");
      data::write_npy(label_path, {std::size_t(ri.height), std::size_t(ri.width)}, ri.label);
    }
    if (!flags->png.empty()) data::write_png(flags->png, data::range_image_picture(ri));
    const auto& s = projection.stats;
    const nlohmann::json summary = {{"out", flags->out},          {"shape", shape},
                                    {"points", s.points},         {"nonfinite", s.nonfinite},
                                    {"zero_range", s.zero_range}, {"outside_fov", s.outside_fov},
                                    {"occluded", s.occluded},     {"pixels_filled_full", s.pixels_filled},
                                    {"returns", ri.returns()}};
    if (flags->json) {
      std::cout << summary.dump() << "\n";
    } else {
      std::cout << "wrote " << flags->out << " (3, " << ri.height << ", " << ri.width << "): " << ri.returns()
                << " pixels with a return; of " << s.points << " points, " << s.nonfinite << " non-finite, "
                << s.outside_fov << " outside the field of view, " << s.occluded << " lost to nearer points\n";
    }
  });
}

}  // namespace glidr::cli
