#include "data/describe.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pcd.hpp"
#include "data/ply.hpp"
#include "data/semantic_kitti.hpp"
#include "data/sequence.hpp"

namespace glidr::data {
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
  return {{"kind", "scan"},   {"points", scan.size()}, {"nonfinite", nonfinite},   {"x", x.to_json()},
          {"y", y.to_json()}, {"z", z.to_json()},      {"range", range.to_json()}, {"intensity", intensity.to_json()}};
}

json label_info(const std::vector<std::uint32_t>& labels) {
  std::map<std::uint16_t, std::size_t> histogram;
  std::size_t movable = 0;
  for (auto label : labels) {
    ++histogram[semantic_id(label)];
    movable += is_movable(semantic_id(label));
  }
  json counts = json::object(), names = json::object();
  for (const auto& [id, count] : histogram) {
    counts[std::to_string(id)] = count;
    names[std::to_string(id)] = std::string(class_name(id));
  }
  return {{"kind", "labels"},
          {"points", labels.size()},
          {"labels", counts},
          {"label_names", names},
          {"movable_points", movable}};
}

json npy_info(const NpyArray& array) {
  Extent values;
  std::size_t nonfinite = 0;
  for (float v : array.to_float32()) {
    if (std::isfinite(v))
      values.add(v);
    else
      ++nonfinite;
  }
  return {{"kind", "npy"},
          {"shape", array.shape},
          {"dtype", dtype_name(array.dtype)},
          {"elements", array.size()},
          {"nonfinite", nonfinite},
          {"values", values.to_json()}};
}

json sequence_info(const std::filesystem::path& dir) {
  const auto seq = open_sequence(dir);
  std::size_t points = 0;
  for (const auto& scan : seq.scans) points += std::filesystem::file_size(scan) / sizeof(PointXYZI);
  json info = {{"kind", "sequence"},         {"frames", seq.frames()},      {"points", points},
               {"labels", seq.has_labels()}, {"calib", !seq.calib.empty()}, {"times", !seq.times.empty()}};
  info["poses"] = seq.poses.empty() ? json(nullptr) : json(read_poses(seq.poses).size());
  info["static_twin"] = is_sequence_dir(dir / "static") || std::filesystem::is_directory(dir / "static" / "velodyne");
  return info;
}

}  // namespace

json describe(const std::filesystem::path& p, const std::filesystem::path& labels) {
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return sequence_info(p);
  if (is_scan_extension(p.extension())) {
    const auto scan = read_scan(p);
    json info = scan_info(scan);
    if (!labels.empty()) info.update(label_info(read_labels(labels, (long long)scan.size())));
    info["kind"] = "scan";
    return info;
  }
  if (p.extension() == ".label") return label_info(read_labels(p));
  if (p.extension() == ".npy") return npy_info(read_npy(p));
  if (p.extension() == ".ply") {
    json info = scan_info(read_ply(p));
    info["kind"] = "ply";
    return info;
  }
  if (!std::filesystem::exists(p, ec)) fail_io(p, "no such file");
  fail(p, "unknown file type (expected .bin, .pcd, .label, .npy, .ply or a sequence folder)");
}

}  // namespace glidr::data
