#pragma once
// What KISS-ICP does to a frame before registering it (Vizzo et al., RA-L 2023): optional
// constant-velocity deskew, a range filter, and voxel downsampling that keeps the first point
// of every voxel (0.5 v for the map, then 1.5 v of that for the registration source).
#include <vector>

#include "core/points.hpp"

namespace glidr::odometry {

/// The x, y, z of a scan, in double, without its non-finite points.
Points3d to_points(const Scan& scan);

/// The points with min_range < |p| < max_range (metres, sensor frame), in order.
Points3d range_filter(const Points3d& points, double min_range, double max_range);

/// The first point of each voxel of side `voxel_size`, in input order.
Points3d voxel_downsample(const Points3d& points, double voxel_size);

/// Per-point acquisition times in [0, 1] of a spinning LiDAR read from its azimuth, for scans
/// without stored times (KITTI): t = 0.5 (1 - atan2(y, x) / pi), the sweep turning clockwise
/// seen from above and starting and ending behind the sensor, as the HDL-64E of KITTI does.
std::vector<double> azimuth_timestamps(const Points3d& points);

/// Constant-velocity motion compensation: point i, taken at time t_i in [0, 1] of the sweep,
/// moves to the sensor frame at mid-sweep, p' = exp((t_i - 0.5) log(T_prev_cur)) p, where
/// T_prev_cur is the last frame-to-frame motion (KISS-ICP's deskew). `timestamps` has one
/// entry per point.
Points3d deskew(const Points3d& points, const std::vector<double>& timestamps, const Eigen::Matrix4d& T_prev_cur);

/// T * p for every point.
Points3d transform_points(const Points3d& points, const Eigen::Matrix4d& T);

}  // namespace glidr::odometry
