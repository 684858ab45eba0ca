#pragma once
// The point types, one per use and precision:
//  - PointXYZI / Scan: a LiDAR return as KITTI stores it (float32 x, y, z in metres, reflectance);
//  - Points3f: float x, y, z (metrics, the network's world);
//  - Points3d: double x, y, z (odometry, poses).
#include <Eigen/Core>
#include <vector>

namespace glidr {

/// One Velodyne return as stored in KITTI .bin files: float32 x, y, z (metres, LiDAR frame) and
/// reflectance in [0, 1]. 16 bytes, no padding, so a scan is read with one fread.
struct PointXYZI {
  float x, y, z, intensity;
};
static_assert(sizeof(PointXYZI) == 16, "KITTI points are 16 bytes");

using Scan = std::vector<PointXYZI>;
using Points3f = std::vector<Eigen::Vector3f>;
using Points3d = std::vector<Eigen::Vector3d>;

}  // namespace glidr
