#pragma once
// `glidr pairs`: paired scans for a whole labelled sequence, with one sector choice per window.
//
// Output (DIR = out): DIR/sequences/XX/{velodyne,labels}/ the dynamic copies,
// DIR/sequences/XX/static/{velodyne,labels}/ the static copies (the simulator's layout), and
// DIR/pairs/SPLIT/{dynamic,static}/K.npy range-image pairs, float32 (N, 3, 64, 1024 / 8) through
// the sensor's projection (PairOptions::sensor: hdl64, rows by elevation, or hdl64-rings, rows by
// laser from the scans' point order, which the copies keep), K = 100 * sequence number + chunk.
#include <filesystem>
#include <functional>
#include <string>

#include "pairs/pairs.hpp"

namespace glidr::pairs {

struct GenerateOptions {
  std::filesystem::path in;  // ROOT holding sequences/XX/{velodyne,labels}
  std::string sequence;      // XX
  std::filesystem::path out;
  std::string split;  // empty: the authors' KITTI split (00-02, 04-07, 09, 10 train; 03 val; 08 test; others test)
  int window = 10;    // frames that share one source-to-target choice
  std::uint64_t seed = 0;
  int pair_col_stride = 8;
  int chunk = 250;
  PairOptions pair;
};

struct FrameReport {
  int frame = 0;
  SectorChoice choice;
  int objects_moved = 0;
  std::size_t points_moved = 0, points_occluded = 0;
  int movable_objects = 0;
};

struct GenerateSummary {
  int frames = 0, frames_with_insertion = 0;
  std::string split;
};

/// The authors' split of a KITTI sequence id.
std::string kitti_split(const std::string& sequence);

/// Generates the pairs of one sequence; `report` is called after every frame. Fails (one line
/// naming the file) on missing labels or a label/scan count mismatch.
GenerateSummary generate_pairs(const GenerateOptions& options, const std::function<void(const FrameReport&)>& report);

}  // namespace glidr::pairs
