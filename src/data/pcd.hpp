#pragma once
// Point Cloud Library's PCD files (v0.6/v0.7), as PCL, Autoware and most ROS tools write them:
// a text header (FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, POINTS, DATA) and a body that is
// ascii (a point a line), binary (point after point, the fields packed) or binary_compressed
// (a uint32 compressed and uncompressed size, then LZF-compressed bytes holding the fields one
// after another: every point's x, then every point's y, ...).
#include <filesystem>
#include <string>

#include "core/points.hpp"

namespace glidr::data {

/// Reads x, y, z (float32 or float64) and, when present, intensity (any numeric type, its value
/// as it is) of every point; a cloud without intensity reads 0. Organised clouds (HEIGHT > 1)
/// read row after row. POINTS is the truth: bytes after the last point are ignored (PCL writes
/// some), too few are an error. Non-finite coordinates are kept as they are (the projection drops
/// and counts them). Fails with one line naming the file and the problem on a missing file, a bad
/// header, a missing or non-float x/y/z, a count mismatch, a truncated or corrupt body.
Scan read_pcd(const std::filesystem::path& path);

/// Writes binary PCD v0.7: FIELDS x y z intensity, float32, HEIGHT 1 (atomically).
void write_pcd(const std::filesystem::path& path, const Scan& points);

/// Reads a scan by its extension: .bin (KITTI) or .pcd; fails naming the file otherwise.
Scan read_scan(const std::filesystem::path& path);

/// True for the extensions read_scan reads (".bin", ".pcd").
bool is_scan_extension(const std::filesystem::path& extension);

}  // namespace glidr::data
