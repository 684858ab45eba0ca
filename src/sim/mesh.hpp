#pragma once
// Triangle meshes of the simulator's primitives (world frame, metres, z up).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

namespace glidr::sim {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices, counter-clockwise seen from outside

  void append(const Mesh& other);
  std::size_t size() const { return triangles.size(); }
};

/// An oriented box: footprint centre (x, y), yaw (rad), footprint length (along yaw) x width,
/// from z0 to z1.
Mesh box(const Eigen::Vector2f& centre, float yaw, float length, float width, float z0, float z1);

/// A vertical prism of `sides` faces approximating a cylinder of `radius` from z0 to z1.
Mesh cylinder(const Eigen::Vector2f& centre, float radius, float z0, float z1, int sides = 10);

/// An icosphere (`subdivisions` times refined icosahedron) of `radius`; `roughness` scales each
/// vertex's radius by 1 + roughness * u(-1, 1) with u drawn from `seed` (tree crowns).
Mesh sphere(const Eigen::Vector3f& centre, float radius, int subdivisions = 2, float roughness = 0.f,
            std::uint64_t seed = 0);

/// A height field from (x0, y0) to (x1, y1): a grid of about `cell` metres whose vertices lie at
/// height(x, y), two triangles a cell, facing up.
Mesh height_field(float x0, float y0, float x1, float y1, float cell,
                  const std::function<float(const Eigen::Vector2f&)>& height);

/// A raised strip along a polyline: for each polyline segment, the band between lateral offsets
/// `inner` and `outer` (left of the direction of travel when positive), top at `height`, with a
/// vertical kerb face on the inner edge (sidewalks).
Mesh raised_strip(const std::vector<Eigen::Vector2f>& polyline, float inner, float outer, float height);

}  // namespace glidr::sim
