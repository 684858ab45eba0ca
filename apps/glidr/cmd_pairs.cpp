// glidr pairs: the paper's paired-scan generation for a labelled sequence.
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "pairs/generate.hpp"

namespace glidr::cli {

void register_pairs(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("pairs", "Make dynamic/static training pairs from a labelled sequence (paper's KITTI method)");
  auto o = std::make_shared<pairs::GenerateOptions>();
  auto in = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  cmd->add_option("--in", *in, "ROOT holding sequences/XX/{velodyne,labels}")->required();
  cmd->add_option("--sequence", o->sequence, "Sequence id XX")->required();
  cmd->add_option("--out", *out, "Output folder")->required();
  cmd->add_option("--sectors", o->pair.sectors, "Azimuth sectors")->capture_default_str();
  cmd->add_option("--window", o->window, "Frames that keep one source-to-target choice")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the target draw among valid sectors")->capture_default_str();
  cmd->add_option("--split", o->split, "Split folder for the pair arrays (default: the authors' KITTI split)");
  auto sensor = std::make_shared<std::string>("hdl64");
  cmd->add_option("--sensor", *sensor,
                  "The images' rows: hdl64 (by elevation) or hdl64-rings (by laser, from the scans' point order, as "
                  "glidr augment's default)")
      ->capture_default_str()
      ->check(CLI::IsMember({"hdl64", "hdl64-rings"}));
  cmd->callback([=] {
    if (o->pair.sectors < 2) throw CLI::ValidationError("--sectors", "at least 2");
    if (o->window < 1) throw CLI::ValidationError("--window", "must be positive");
    pairs::GenerateOptions options = *o;
    options.pair.sensor = data::sensor_profile(*sensor);
    options.in = *in;
    options.out = *out;
    pairs::generate_pairs(options, [](const pairs::FrameReport& r) {
      const bool moved = r.choice.target >= 0;
      const nlohmann::json line = {{"frame", r.frame},
                                   {"source_sector", moved ? nlohmann::json(r.choice.source) : nlohmann::json(nullptr)},
                                   {"target_sector", moved ? nlohmann::json(r.choice.target) : nlohmann::json(nullptr)},
                                   {"objects_moved", r.objects_moved},
                                   {"points_moved", r.points_moved},
                                   {"points_occluded", r.points_occluded},
                                   {"movable_objects", r.movable_objects}};
      nlohmann::json out = line;
      if (r.movable_objects == 0) out["note"] = "no movable objects: the dynamic copy equals the static copy";
      std::cout << out.dump() << "\n";
    });
  });
}

}  // namespace glidr::cli
