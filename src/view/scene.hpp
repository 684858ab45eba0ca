#pragma once
// What `glidr view` shows, read from a scan, a sequence folder or an augmented folder:
//   SCAN.bin|.pcd   one frame, its points (labels from the sibling labels/ folder, if any);
//   SEQ/            every frame of velodyne/, its labels/ and, with poses.txt, the trajectory;
//   AUGMENTED_DIR/  `glidr augment`'s output (it holds augment.json, which names the input):
//                   the input's points coloured by the mask (labels/), and the augmented static
//                   scan: npy/ (the network's images, `augment --npy`) where present, else
//                   velodyne/ (the SLAM input that augment wrote, named by its kind).
// Each layer of a frame is decimated to at most Options::max_points by a fixed stride, so a long
// sequence stays a page a browser opens.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/points.hpp"

namespace glidr::view {

struct Options {
  std::size_t max_points = 30000;  // per layer and frame; 0: all
  std::size_t max_frames = 0;      // 0: all
  std::size_t every = 1;           // every K-th frame
  std::filesystem::path input;     // an augmented folder's input, overriding augment.json's
};

/// The page stores coordinates in centimetres as int16: points farther than this along an axis
/// (metres, LiDAR frame) are left out.
constexpr float kMaxCoordinate = 327.f;

/// A point's class for colouring: its mask or label.
enum class PointClass : std::uint8_t { Unlabelled = 0, Static = 1, Dynamic = 2 };

/// The class of a .label value: 0 unlabelled; the mask's 251 and SemanticKITTI's moving-* ids
/// (252-259) dynamic; anything else (the mask's 9, every other SemanticKITTI class) static.
PointClass point_class(std::uint32_t label);

struct Layer {
  std::string name;                 // "input", "augmented"
  Points3f points;                  // [N, 3] metres, LiDAR frame; finite
  std::vector<PointClass> classes;  // one per point, or empty (no labels)
  std::size_t total = 0;            // finite points before decimation
};

struct Frame {
  std::string stem;
  Eigen::Matrix4d T_world_lidar = Eigen::Matrix4d::Identity();
  std::vector<Layer> layers;
};

struct Scene {
  std::string title;            // the folder or file shown
  std::string classes_name;     // "mask" or "labels (moving)"; empty: no frame has classes
  std::string augmented_name;   // what the "augmented" layer is; empty: none
  bool has_trajectory = false;  // the frames' poses are a trajectory (poses.txt)
  std::vector<Frame> frames;
};

/// True for `glidr augment`'s output folder (it holds augment.json).
bool is_augmented_folder(const std::filesystem::path& in);

/// Reads and decimates; fails with one line naming the file (a missing input, a label count that
/// is not the scan's, poses that do not pair with the frames, Options out of range).
Scene load_scene(const std::filesystem::path& in, const Options& options);

}  // namespace glidr::view
