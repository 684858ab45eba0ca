#pragma once
// Paired-scan generation from a labelled scan (paper, "Paired Scan Generation"):
//   static copy  = the scan without its movable-class points;
//   dynamic copy = the static copy plus the movable objects (instances) of the *source* sector,
//                  rotated about the sensor's vertical axis into an empty *target* sector, with
//                  the static points they would hide removed.
// The scan is split into `sectors` equal azimuth sectors; sector s covers azimuths
// [-pi + s * 2 pi / sectors, -pi + (s + 1) * 2 pi / sectors).
//
// Target criterion (documented choice): a sector with no movable object in the original scan
// that has at least `min_road_points` road points (road, parking, lane marking), where every
// moved object lands in free space: at most 20 % of its points fall on range-image pixels whose
// static surface is nearer than the object (the object would stand inside or behind a wall).
// Among the valid sectors one is drawn at random from `seed` (so that insertions vary across
// windows and runs); none valid: nothing is inserted.
#include <cstdint>
#include <optional>
#include <vector>

#include "data/kitti.hpp"
#include "data/projection.hpp"

namespace glidr::pairs {

struct PairOptions {
  int sectors = 8;
  int min_road_points = 200;
  /// The occlusion image's rows, and the pair images': by elevation (hdl64) or by laser
  /// (hdl64-rings: from the scan's point order, carried by every moved point; the dynamic copy is
  /// stored laser by laser, as the scan was). A scan whose lasers its order does not give is refused.
  data::SensorProfile sensor = data::sensor_profile("hdl64");
  int occlusion_width = 1024;
  int occlusion_spread = 1;  // "nearby pixel": columns on each side an inserted point also hides
};

/// The source-to-target choice, kept across the frames of a window (contiguity).
struct SectorChoice {
  int source = -1, target = -1;
};

struct PairFrame {
  Scan static_points, dynamic_points;
  std::vector<std::uint32_t> static_labels, dynamic_labels;
  SectorChoice choice;  // target -1: nothing inserted
  int objects_moved = 0;
  std::size_t points_moved = 0;
  std::size_t points_occluded = 0;
  int movable_objects = 0;  // in the original scan
};

/// Sector of azimuth atan2(y, x).
int sector_of(float x, float y, int sectors);

/// Chooses source and target for this scan (see the criterion above); nullopt when the scan has
/// no movable object or no valid target.
std::optional<SectorChoice> choose_sectors(const Scan& scan, const std::vector<std::uint32_t>& labels,
                                           const PairOptions& options, std::uint64_t seed = 0);

/// Builds the pair. With `choice` given (a window's earlier choice) it is used as it is;
/// otherwise choose_sectors decides. Non-finite points are dropped from both copies.
PairFrame make_pair(const Scan& scan, const std::vector<std::uint32_t>& labels, const PairOptions& options,
                    const std::optional<SectorChoice>& choice = std::nullopt, std::uint64_t seed = 0);

}  // namespace glidr::pairs
