#pragma once
// sensor_msgs/PointCloud2, the message every ROS LiDAR driver publishes, to and from our scans.
#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/points.hpp"

namespace glidr::ros_io {

/// The .label values of the mask clouds (as SemanticKITTI's: static is 9, "building", dynamic 251,
/// "moving-car"; augment's labels/ folder writes the same).
constexpr std::uint32_t kStaticLabel = 9, kDynamicLabel = 251;

/// The most points a cloud may hold here (as a .bin scan: 2^26; a real scan has about 120,000).
constexpr std::size_t kMaxCloudPoints = std::size_t(1) << 26;

/// x, y, z (float32 or float64) and, when present, intensity (any numeric type, its value as it
/// is; else 0) of every point, row after row. Throws Error naming the problem: no x, y or z, a
/// field outside the point, a point_step or row_step too small, data shorter than height x
/// row_step (a partial message), a big-endian cloud, over kMaxCloudPoints points. An empty cloud
/// reads as no point.
Scan from_cloud(const sensor_msgs::PointCloud2& cloud);

/// A PointCloud2 from its ROS serialisation, as a bag stores it: every length is checked against
/// the bytes before anything is allocated for it (ROS's own deserialiser allocates what a length
/// claims). Throws Error for bytes cut short or left over.
sensor_msgs::PointCloud2 parse_cloud(const std::uint8_t* bytes, std::size_t size);

/// An unorganised (height 1) cloud of float32 x, y, z, intensity stamped `stamp_ns` (ns since
/// the epoch, >= 0); with `labels` (one per point) also a uint32 `label` field.
sensor_msgs::PointCloud2 to_cloud(const Scan& points, std::int64_t stamp_ns, const std::string& frame_id,
                                  const std::vector<std::uint32_t>* labels = nullptr);

/// The `label` field of a cloud written by to_cloud with labels.
std::vector<std::uint32_t> cloud_labels(const sensor_msgs::PointCloud2& cloud);

}  // namespace glidr::ros_io
