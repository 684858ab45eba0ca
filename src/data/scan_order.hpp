#pragma once
// Scan unfolding (Triess et al., "Scan-based Semantic Segmentation of LiDAR Point Clouds: An
// Experimental Study", IV 2020): the laser of each point of a raw scan that stores its lasers one
// after another, top first, each sweeping one turn counter-clockwise (increasing atan2(y, x)) from
// the same cut, as KITTI's .bin do. SensorProfile::rows_from_scan_order makes it the image's rows.
#include <cstdint>
#include <vector>

#include "core/error.hpp"
#include "core/points.hpp"

namespace glidr::data {

/// The refusal of a scan whose point order does not give its lasers (a partial scan, or one not
/// stored laser by laser): a run over many frames may project such a frame by elevation instead.
class ScanOrderError : public Error {
 public:
  using Error::Error;
};

/// The laser of each point. With the azimuth measured from the cut, a laser ends where the
/// azimuth falls back by more than half a turn once the laser has swept more than a quarter turn;
/// a step back across the cut (the azimuth jitters by up to a few degrees) sweeps nothing. The cut
/// is first taken at the scan's first point; where the first laser's returns begin past the true
/// cut, each later laser's points between the two would fall to the laser above, so the cut is
/// then moved back over the azimuths where the lasers' last points lie nearer the next laser's
/// median elevation than their own (in 0.25 deg steps, at most 45 deg), and the lasers found
/// again. -1 for a point without an azimuth (non-finite, or on the z axis); every point of a scan
/// without one is -1. Throws ScanOrderError unless exactly `beams` lasers are found.
std::vector<std::int32_t> scan_order_rows(const Scan& scan, int beams);

}  // namespace glidr::data
