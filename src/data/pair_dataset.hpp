#pragma once
// Paired dynamic/static range-image data sets in the layouts of the authors' releases:
//   KITTI:          DIR/dynamic/{i}.npy + DIR/static/{i}.npy, float xyz arrays [N, 3, H, W]
//   CARLA-64/ARD-16: DIR/d{i}.npy + DIR/s{i}.npy, polar arrays [N, 2, H, W] = (horizontal
//                   range, z), azimuth = linspace(0, 2 pi, W)
// Our simulator and `glidr pairs` write the KITTI layout. Files are numbered from 0; a [3, H, W]
// (or [2, H, W]) array is read as N = 1.
#include <filesystem>
#include <vector>

namespace glidr::data {

enum class PairLayout { KittiXyz, Polar };

struct PairFile {
  std::filesystem::path dynamic, static_;
};

struct PairDataset {
  std::filesystem::path dir;
  PairLayout layout = PairLayout::KittiXyz;
  std::vector<PairFile> files;  // ordered by the number i
};

/// Detects the layout of `dir` and lists its pair files. Fails when neither layout is present or
/// when a dynamic file has no static twin.
PairDataset open_pair_dataset(const std::filesystem::path& dir);

/// One array of range images as [N, 3, H, W] xyz metres (a [3, H, W] array is N = 1; polar
/// arrays are converted). Fails naming the file on another shape or a non-float dtype.
struct XyzImages {
  std::vector<std::size_t> shape;  // [N, 3, H, W]
  std::vector<float> xyz;
};
XyzImages read_xyz_images(const std::filesystem::path& path, PairLayout layout);

struct PairArrays {
  int count = 0, height = 0, width = 0;
  std::vector<float> dynamic_xyz;  // [count, 3, H, W] metres
  std::vector<float> static_xyz;   // [count, 3, H, W] metres
};

/// Loads one pair file (both arrays, converted to xyz). Fails when shapes disagree or are not
/// [N, 3|2, H, W].
PairArrays load_pair_file(const PairFile& file, PairLayout layout);

}  // namespace glidr::data
