#pragma once
// sensor_msgs/PointCloud2, the message every ROS LiDAR driver publishes, to and from our scans.
#include <sensor_msgs/PointCloud2.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/points.hpp"

namespace glidr::ros_io {

/// The .label values of the mask clouds (as SemanticKITTI's: static is 9, "building", dynamic 251,
/// "moving-car"; augment's labels/ folder writes the same).
constexpr std::uint32_t kStaticLabel = 9, kDynamicLabel = 251;

/// x, y, z (float32 or float64) and, when present, intensity (any numeric type, its value as it
/// is; else 0) of every point, row after row. Throws Error naming the problem: no x, y or z, a
/// field outside the point, a point_step or row_step too small, data shorter than height x
/// row_step (a partial message), a big-endian cloud. An empty cloud reads as no point.
Scan from_cloud(const sensor_msgs::PointCloud2& cloud);

/// An unorganised (height 1) cloud of float32 x, y, z, intensity; with `labels` (one per point)
/// also a uint32 `label` field.
sensor_msgs::PointCloud2 to_cloud(const Scan& points, double stamp, const std::string& frame_id,
                                  const std::vector<std::uint32_t>* labels = nullptr);

/// The `label` field of a cloud written by to_cloud with labels.
std::vector<std::uint32_t> cloud_labels(const sensor_msgs::PointCloud2& cloud);

}  // namespace glidr::ros_io
