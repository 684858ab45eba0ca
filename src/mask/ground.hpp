#pragma once
// Label-free ground removal by a grid height test: the x-y plane is cut into square cells, the
// local ground height of a cell is the lowest point within `radius_cells` cells of it (so a cell
// covered by a car roof still sees the road around the car; optionally, a cell's lowest point far
// under its neighbours' is set aside first as a reflection), and a point is ground when it lies
// less than `max_height` above its cell's local ground height. Slopes up to about
// max_height / (radius_cells * cell) are followed; curbs and the lowest parts of walls are
// ground too, which is harmless for the mask (they are static).
#include <cstdint>
#include <limits>
#include <vector>

#include "data/kitti.hpp"

namespace glidr::mask {

struct GroundOptions {
  float cell = 1.0f;        // metres
  int radius_cells = 2;     // the local ground height looks this many cells around
  float max_height = 0.3f;  // metres above the local ground height
  /// metres: a cell's lowest point this far under the median lowest point of its occupied
  /// neighbours (three or more) is taken for a reflection (a shiny tanker's returns mirrored under
  /// the road), and the cell takes that median; infinite: every cell keeps its lowest point
  float max_drop = std::numeric_limits<float>::infinity();
};

/// Each point's local ground height, z metres in the scan's frame; NaN for non-finite points and
/// those 1,000 km out or farther (in no cell).
std::vector<float> local_ground_heights(const Scan& scan, const GroundOptions& options = {});

/// One flag per point: 1 for ground. Non-finite and out-of-reach points are not ground.
std::vector<std::uint8_t> ground_points(const Scan& scan, const GroundOptions& options = {});
/// The same from the heights of local_ground_heights(scan, options); throws Error when their count
/// is not the scan's.
std::vector<std::uint8_t> ground_points(const Scan& scan, const std::vector<float>& heights,
                                        const GroundOptions& options);

}  // namespace glidr::mask
