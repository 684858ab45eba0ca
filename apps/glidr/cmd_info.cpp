// glidr info PATH: what a .bin, .label, .npy, .ply or sequence folder holds.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>

#include "commands.hpp"
#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/ply.hpp"
#include "data/semantic_kitti.hpp"
#include "data/sequence.hpp"

namespace glidr::cli {
namespace {

using nlohmann::json;

struct Extent {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
  json to_json() const { return min <= max ? json{{"min", min}, {"max", max}} : json(nullptr); }
};

json scan_info(const Scan& scan) {
  Extent x, y, z, range, intensity;
  std::size_t nonfinite = 0;
  for (const auto& p : scan) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      ++nonfinite;
      continue;
    }
    x.add(p.x);
    y.add(p.y);
    z.add(p.z);
    range.add(std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z));
    intensity.add(p.intensity);
  }
  return {{"kind", "scan"},        {"points", scan.size()}, {"nonfinite", nonfinite},
          {"x", x.to_json()},      {"y", y.to_json()},      {"z", z.to_json()},
          {"range", range.to_json()}, {"intensity", intensity.to_json()}};
}

json label_info(const std::vector<std::uint32_t>& labels) {
  std::map<std::uint16_t, std::size_t> histogram;
  std::size_t movable = 0;
  for (auto label : labels) {
    ++histogram[data::semantic_id(label)];
    movable += data::is_movable(data::semantic_id(label));
  }
  json counts = json::object(), names = json::object();
  for (const auto& [id, count] : histogram) {
    counts[std::to_string(id)] = count;
    names[std::to_string(id)] = std::string(data::class_name(id));
  }
  return {{"kind", "labels"}, {"points", labels.size()}, {"labels", counts}, {"label_names", names},
          {"movable_points", movable}};
}

json npy_info(const data::NpyArray& array) {
  Extent values;
  std::size_t nonfinite = 0;
  for (float v : array.to_float32()) {
    if (std::isfinite(v))
      values.add(v);
    else
      ++nonfinite;
  }
  return {{"kind", "npy"}, {"shape", array.shape}, {"dtype", data::dtype_name(array.dtype)},
          {"elements", array.size()}, {"nonfinite", nonfinite}, {"values", values.to_json()}};
}

json sequence_info(const std::filesystem::path& dir) {
  const auto seq = data::open_sequence(dir);
  std::size_t points = 0;
  for (const auto& scan : seq.scans) points += std::filesystem::file_size(scan) / sizeof(PointXYZI);
  json info = {{"kind", "sequence"}, {"frames", seq.frames()}, {"points", points},
               {"labels", seq.has_labels()}, {"calib", !seq.calib.empty()}, {"times", !seq.times.empty()}};
  info["poses"] = seq.poses.empty() ? json(nullptr) : json(data::read_poses(seq.poses).size());
  info["static_twin"] = data::is_sequence_dir(dir / "static") || std::filesystem::is_directory(dir / "static" / "velodyne");
  return info;
}

void print_text(const json& info, const std::string& path) {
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
  auto* cmd = app.add_subcommand("info", "Describe a .bin scan, .label file, .npy array, .ply cloud or sequence folder");
  auto path = std::make_shared<std::string>();
  auto labels = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  cmd->add_option("path", *path, "File or sequence folder")->required();
  cmd->add_option("--labels", *labels, "With a .bin: its .label file (adds the label histogram)");
  cmd->add_flag("--json", *as_json, "Print one JSON object");
  cmd->callback([=] {
    const std::filesystem::path p(*path);
    json info;
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) {
      info = sequence_info(p);
    } else if (p.extension() == ".bin") {
      const auto scan = data::read_bin(p);
      info = scan_info(scan);
      if (!labels->empty()) info.update(label_info(data::read_labels(*labels, (long long)scan.size())));
      info["kind"] = "scan";
    } else if (p.extension() == ".label") {
      info = label_info(data::read_labels(p));
    } else if (p.extension() == ".npy") {
      info = npy_info(data::read_npy(p));
    } else if (p.extension() == ".ply") {
      info = scan_info(data::read_ply(p));
      info["kind"] = "ply";
    } else {
      fail(p, std::filesystem::exists(p, ec) ? "unknown file type (expected .bin, .label, .npy, .ply or a sequence folder)"
                                             : "no such file");
    }
    if (*as_json)
      std::cout << info.dump() << "\n";
    else
      print_text(info, *path);
  });
}

}  // namespace glidr::cli
