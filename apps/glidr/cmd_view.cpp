// glidr view: a scan, sequence or augmented folder as one self-contained 3D viewer page (HTML).
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "view/page.hpp"
#include "view/scene.hpp"

namespace glidr::cli {

void register_view(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "view", "Write a 3D viewer page (one HTML file, no network) of a scan, a sequence or an augmented folder");
  struct Flags {
    std::string in, input, out;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  auto options = std::make_shared<view::Options>();
  cmd->add_option("--in", flags->in,
                  "A .bin or .pcd scan, a sequence folder (velodyne/), or the output folder of glidr augment")
      ->required();
  cmd->add_option("--input", flags->input,
                  "An augmented folder's input scan or sequence (default: the one its augment.json names)");
  cmd->add_option("--out", flags->out, "The page to write (.html)")->required();
  cmd->add_option("--max-points", options->max_points,
                  "Points per layer and frame, decimated by a fixed stride (0: all)")
      ->capture_default_str();
  cmd->add_option("--max-frames", options->max_frames, "Frames on the page (0: all)")->capture_default_str();
  cmd->add_option("--every", options->every, "Every K-th frame")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_flag("--json", flags->json, "Print what the page holds as JSON");
  cmd->callback([=] {
    check_output_target(flags->out);
    options->input = flags->input;
    const view::Scene scene = view::load_scene(flags->in, *options);
    view::write_page(flags->out, scene);
    std::size_t points = 0;
    for (const auto& frame : scene.frames)
      for (const auto& layer : frame.layers) points += layer.points.size();
    const auto bytes = std::filesystem::file_size(flags->out);
    if (flags->json) {
      std::cout << nlohmann::json{{"out", flags->out},
                                  {"frames", scene.frames.size()},
                                  {"points", points},
                                  {"bytes", bytes},
                                  {"classes", scene.classes_name},
                                  {"augmented", scene.augmented_name},
                                  {"trajectory", scene.has_trajectory}}
                       .dump()
                << "\n";
    } else {
      std::cout << "wrote " << flags->out << ": " << scene.frames.size() << " frames, " << points << " points, "
                << bytes / 1024 << " KiB\n";
    }
  });
}

}  // namespace glidr::cli
