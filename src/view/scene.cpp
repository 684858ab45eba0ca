#include "view/scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pcd.hpp"
#include "data/semantic_kitti.hpp"
#include "data/sequence.hpp"
#include "mask/dynamic_mask.hpp"
#include "odometry/trajectory_metrics.hpp"

namespace glidr::view {
namespace fs = std::filesystem;

namespace {

/// One frame's files: its scan, and its labels where there are any.
struct FrameFiles {
  std::string stem;
  fs::path scan, labels;
};

/// A scan or a sequence folder as frames. A lone scan's labels are its sibling labels/ folder's.
std::vector<FrameFiles> list_frames(const fs::path& in) {
  std::vector<FrameFiles> frames;
  if (fs::is_directory(in)) {
    const data::SequenceFiles seq = data::open_sequence(in);
    for (std::size_t i = 0; i < seq.frames(); ++i)
      frames.push_back({seq.scans[i].stem().string(), seq.scans[i], seq.has_labels() ? seq.labels[i] : fs::path()});
    return frames;
  }
  std::error_code ec;
  if (!fs::exists(in, ec)) fail_io(in, "no such file or folder");
  if (!data::is_scan_extension(in.extension()))
    fail(in, "not a scan (.bin or .pcd), a sequence folder (holding velodyne/) or an augmented folder");
  frames.push_back({in.stem().string(), in, data::sibling_labels(in)});
  return frames;
}

/// Every finite point within the page's range, with its class where labels are given.
Layer make_layer(std::string name, const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>* labels,
                 std::size_t max_points) {
  Layer layer;
  layer.name = std::move(name);
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite() && points[i].cwiseAbs().maxCoeff() <= kMaxCoordinate) kept.push_back(i);
  layer.total = kept.size();
  const std::size_t stride = max_points == 0 ? 1 : (kept.size() + max_points - 1) / max_points;
  for (std::size_t k = 0; k < kept.size(); k += std::max<std::size_t>(stride, 1)) {
    layer.points.push_back(points[kept[k]]);
    if (labels) layer.classes.push_back(point_class((*labels)[kept[k]]));
  }
  return layer;
}

Points3f xyz(const Scan& scan) {
  Points3f points;
  points.reserve(scan.size());
  for (const auto& p : scan) points.emplace_back(p.x, p.y, p.z);
  return points;
}

/// The augmented image npy/STEM.npy ([3, h, w] float32 metres) as points: its pixels with a return.
Points3f image_points(const fs::path& path) {
  const data::NpyArray image = data::read_npy(path);
  if (image.shape.size() != 3 || image.shape[0] != 3)
    fail(path, "an augmented image is (3, H, W), not " + image.shape_string());
  const std::vector<float> values = image.to_float32();
  const std::size_t pixels = image.shape[1] * image.shape[2];
  Points3f points;
  for (std::size_t i = 0; i < pixels; ++i) {
    const Eigen::Vector3f p(values[i], values[pixels + i], values[2 * pixels + i]);
    if (!p.isZero()) points.push_back(p);
  }
  return points;
}

/// T_world_lidar of each frame of `folder`, from its poses.txt (KITTI's camera poses carried to the
/// LiDAR by calib.txt's Tr); empty where there is none.
std::vector<Eigen::Matrix4d> lidar_poses(const fs::path& folder, std::size_t frames) {
  std::error_code ec;
  if (!fs::is_directory(folder) || !fs::exists(folder / "poses.txt", ec)) return {};
  std::vector<Eigen::Matrix4d> poses = data::read_poses(folder / "poses.txt");
  if (poses.size() != frames)
    fail(folder / "poses.txt",
         std::to_string(poses.size()) + " poses for " + std::to_string(frames) + " scans (one pose a scan)");
  if (fs::exists(folder / "calib.txt", ec)) {
    const Eigen::Matrix4d Tr = data::read_calib(folder / "calib.txt").T_cam0_velo;
    if (!Tr.isIdentity(1e-12)) poses = odometry::camera_to_lidar_poses(poses, Tr);
  }
  return poses;
}

/// augment.json's input, relative to the augmented folder where it is not absolute.
fs::path augmented_input(const fs::path& folder, const Options& options) {
  if (!options.input.empty()) return options.input;
  const fs::path manifest = folder / "augment.json";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(manifest));
  } catch (const nlohmann::json::exception& e) {
    fail(manifest, std::string("not JSON: ") + e.what());
  }
  if (!j.contains("in") || !j["in"].is_string()) fail(manifest, "has no \"in\" (the augmented input)");
  const fs::path in = j["in"].get<std::string>();
  return in.is_absolute() ? in : folder / in;
}

std::string augmented_kind(const fs::path& folder) {
  try {
    const auto j = nlohmann::json::parse(read_file(folder / "augment.json"));
    if (j.contains("slam_points") && j["slam_points"].is_string())
      return "SLAM input (" + j["slam_points"].get<std::string>() + ")";
  } catch (const nlohmann::json::exception&) {
  }
  return "SLAM input";
}

}  // namespace

PointClass point_class(std::uint32_t label) {
  const std::uint16_t semantic = data::semantic_id(label);
  if (semantic == data::semantic::kUnlabeled) return PointClass::Unlabelled;
  return semantic == mask::kDynamicLabel || data::is_moving(semantic) ? PointClass::Dynamic : PointClass::Static;
}

bool is_augmented_folder(const fs::path& in) {
  std::error_code ec;
  return fs::is_directory(in, ec) && fs::exists(in / "augment.json", ec);
}

Scene load_scene(const fs::path& in, const Options& options) {
  if (options.every == 0) throw Error("view: every must be at least 1 (every K-th frame)");
  const bool augmented = is_augmented_folder(in);
  const std::vector<FrameFiles> shown = list_frames(in);
  // An augmented folder's frames are its input's, found by stem, each with the input's pose at
  // its index there.
  fs::path input;
  std::vector<FrameFiles> inputs;
  std::map<std::string, std::size_t> input_index;
  if (augmented) {
    input = augmented_input(in, options);
    inputs = list_frames(input);
    for (std::size_t i = 0; i < inputs.size(); ++i) input_index.emplace(inputs[i].stem, i);
  }
  const std::vector<Eigen::Matrix4d> poses =
      augmented ? lidar_poses(input, inputs.size()) : lidar_poses(in, shown.size());
  std::error_code ec;
  const bool images = augmented && fs::is_directory(in / "npy", ec);

  Scene scene;
  scene.title = in.string();
  scene.has_trajectory = !poses.empty();
  if (augmented) scene.augmented_name = images ? "augmented static scan (network)" : augmented_kind(in);
  std::vector<std::size_t> picked;
  for (std::size_t i = 0; i < shown.size(); i += options.every) {
    if (options.max_frames && picked.size() == options.max_frames) break;
    picked.push_back(i);
  }
  Progress progress("view", picked.size());
  for (std::size_t i : picked) {
    const FrameFiles& files = shown[i];
    Frame frame;
    frame.stem = files.stem;
    std::size_t pose_index = i;
    fs::path scan = files.scan, labels = files.labels;
    if (augmented) {
      const auto found = input_index.find(files.stem);
      if (found == input_index.end()) fail(input, "has no scan " + files.stem + " (augmented from another input?)");
      pose_index = found->second;
      scan = inputs[pose_index].scan;
    }
    if (!poses.empty()) frame.T_world_lidar = poses[pose_index];
    const Scan points = data::read_scan(scan);
    std::vector<std::uint32_t> label_values;
    if (!labels.empty()) label_values = data::read_labels(labels, (long long)points.size());
    frame.layers.push_back(
        make_layer("input", xyz(points), labels.empty() ? nullptr : &label_values, options.max_points));
    if (augmented) {
      const Points3f out = images ? image_points(in / "npy" / (files.stem + ".npy")) : xyz(data::read_scan(files.scan));
      frame.layers.push_back(make_layer("augmented", out, nullptr, options.max_points));
    }
    if (!labels.empty()) scene.classes_name = augmented ? "mask" : "labels (moving)";
    scene.frames.push_back(std::move(frame));
    progress.update(scene.frames.size());
  }
  progress.finish();
  return scene;
}

}  // namespace glidr::view
