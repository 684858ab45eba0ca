#pragma once
// Binary little-endian PLY export, readable by CloudCompare, Open3D and MeshLab: vertex x, y, z
// (float32), optional intensity (float32), label (uint32) and red, green, blue (uint8).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "data/kitti.hpp"
#include "data/rgb.hpp"

namespace glidr::data {

struct PlyOptions {
  const std::vector<std::uint32_t>* labels = nullptr;  // one per point, or null
  const std::vector<Rgb>* colours = nullptr;           // one per point, or null
  bool intensity = true;
};

void write_ply(const std::filesystem::path& path, const Scan& points, const PlyOptions& options = {});

/// Reads a PLY written by write_ply (or any binary little-endian PLY whose vertex element starts
/// with float x, y, z); returns x, y, z and intensity when present (else 0).
Scan read_ply(const std::filesystem::path& path);

}  // namespace glidr::data
