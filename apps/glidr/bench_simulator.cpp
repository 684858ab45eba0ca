#include <functional>

#include "bench_figures.hpp"
#include "sim/ego.hpp"
#include "sim/raycaster.hpp"
#include "sim/simulate.hpp"

namespace glidr::cli {

void add_simulator_figures(nlohmann::json& figures, int repeats) {
  const sim::Preset preset = sim::make_preset("town-tiny", 0);
  const sim::Town town = sim::generate_town(preset.town, preset.sequences[0].town_seed);
  std::mt19937_64 rng(1);
  const sim::EgoDrive ego = sim::drive(town, 1, 1.73f, rng);
  sim::RayCaster caster(town);
  caster.set_time(0, ego.T_world_lidar[0].block<2, 1>(0, 3).cast<float>());
  const sim::LidarModel lidar = sim::lidar_model("hdl64");
  sim::FramePair frame;
  const double ms = median_ms([&] { caster.cast(lidar, ego.T_world_lidar[0], 1, frame); }, repeats);
  figures["sim_pair_ms"] = ms;
  figures["sim_rays_per_s"] = 2.0 * double(frame.rays()) / (ms / 1000.0);  // static and movable scene per pixel
}

}  // namespace glidr::cli
