#pragma once
// KITTI odometry and SemanticKITTI files: Velodyne scans (.bin), point labels (.label),
// poses.txt, calib.txt and times.txt. Every reader validates its input and throws glidr::Error
// naming the file and the problem; every writer is atomic (AtomicFile).
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/points.hpp"

namespace glidr::data {

/// Reads a .bin scan. Fails on a missing file or a size that is not a multiple of 16 bytes.
/// Non-finite coordinates are kept as they are (the projection drops and counts them).
Scan read_bin(const std::filesystem::path& path);
void write_bin(const std::filesystem::path& path, const Scan& scan);

/// SemanticKITTI label: semantic class id in the low 16 bits, instance id in the high 16 bits.
inline std::uint16_t semantic_id(std::uint32_t label) { return label & 0xFFFFu; }
inline std::uint16_t instance_id(std::uint32_t label) { return label >> 16; }
inline std::uint32_t make_label(std::uint16_t semantic, std::uint16_t instance) {
  return (std::uint32_t(instance) << 16) | semantic;
}

/// Reads a .label file; `expected_points` >= 0 checks its count against the scan's.
std::vector<std::uint32_t> read_labels(const std::filesystem::path& path, long long expected_points = -1);
void write_labels(const std::filesystem::path& path, const std::vector<std::uint32_t>& labels);

/// KITTI poses.txt: one 3x4 row-major matrix per line (12 numbers), completed to 4x4.
/// In KITTI odometry these are T_cam0_world^-1 = T_world_cam0 of the left camera; our simulator
/// writes T_world_lidar with an identity Tr (see README, data formats).
std::vector<Eigen::Matrix4d> read_poses(const std::filesystem::path& path);
void write_poses(const std::filesystem::path& path, const std::vector<Eigen::Matrix4d>& poses);

/// calib.txt: lines "P0: 12 numbers" ... "P3:", and "Tr:" (T_cam0_velo, 3x4). Keys kept by name.
struct Calibration {
  std::map<std::string, Eigen::Matrix<double, 3, 4>> projections;  // P0..P3
  Eigen::Matrix4d T_cam0_velo = Eigen::Matrix4d::Identity();       // "Tr"
};
Calibration read_calib(const std::filesystem::path& path);
void write_calib(const std::filesystem::path& path, const Calibration& calib);

/// times.txt: one timestamp (seconds) per line.
std::vector<double> read_times(const std::filesystem::path& path);
void write_times(const std::filesystem::path& path, const std::vector<double>& times);

}  // namespace glidr::data
