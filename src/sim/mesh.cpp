#include "sim/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

namespace glidr::sim {

void Mesh::append(const Mesh& other) {
  const int offset = int(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

Mesh box(const Eigen::Vector2f& centre, float yaw, float length, float width, float z0, float z1) {
  Mesh mesh;
  const Eigen::Vector2f along(std::cos(yaw), std::sin(yaw)), across(-std::sin(yaw), std::cos(yaw));
  const float hl = 0.5f * length, hw = 0.5f * width;
  const Eigen::Vector2f corners[4] = {centre - hl * along - hw * across, centre + hl * along - hw * across,
                                      centre + hl * along + hw * across, centre - hl * along + hw * across};
  for (float z : {z0, z1})
    for (const auto& c : corners) mesh.vertices.emplace_back(c.x(), c.y(), z);
  // Bottom 0-3, top 4-7; faces wound outward.
  const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& f : faces) {
    mesh.triangles.emplace_back(f[0], f[1], f[2]);
    mesh.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return mesh;
}

Mesh cylinder(const Eigen::Vector2f& centre, float radius, float z0, float z1, int sides) {
  Mesh mesh;
  for (int k = 0; k < sides; ++k) {
    const float a = 2.f * float(M_PI) * float(k) / float(sides);
    const float x = centre.x() + radius * std::cos(a), y = centre.y() + radius * std::sin(a);
    mesh.vertices.emplace_back(x, y, z0);
    mesh.vertices.emplace_back(x, y, z1);
  }
  mesh.vertices.emplace_back(centre.x(), centre.y(), z1);
  const int top = 2 * sides;
  for (int k = 0; k < sides; ++k) {
    const int a = 2 * k, b = 2 * ((k + 1) % sides);
    mesh.triangles.emplace_back(a, b, b + 1);
    mesh.triangles.emplace_back(a, b + 1, a + 1);
    mesh.triangles.emplace_back(a + 1, b + 1, top);
  }
  return mesh;
}

Mesh sphere(const Eigen::Vector3f& centre, float radius, int subdivisions, float roughness, std::uint64_t seed) {
  const float t = (1.f + std::sqrt(5.f)) / 2.f;
  std::vector<Eigen::Vector3f> unit = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                       {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : unit) v.normalize();
  std::vector<Eigen::Vector3i> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      unit.push_back((unit[std::size_t(a)] + unit[std::size_t(b)]).normalized());
      return midpoint[key] = int(unit.size()) - 1;
    };
    std::vector<Eigen::Vector3i> refined;
    for (const auto& f : faces) {
      const int ab = middle(f[0], f[1]), bc = middle(f[1], f[2]), ca = middle(f[2], f[0]);
      refined.insert(refined.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    faces.swap(refined);
  }
  Mesh mesh;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> bump(-1.f, 1.f);
  for (const auto& v : unit) mesh.vertices.push_back(centre + radius * (1.f + roughness * bump(rng)) * v);
  mesh.triangles = faces;
  return mesh;
}

Mesh height_field(float x0, float y0, float x1, float y1, float cell,
                  const std::function<float(const Eigen::Vector2f&)>& height) {
  const int nx = std::max(1, int(std::ceil((x1 - x0) / cell))), ny = std::max(1, int(std::ceil((y1 - y0) / cell)));
  Mesh mesh;
  mesh.vertices.reserve(std::size_t(nx + 1) * std::size_t(ny + 1));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const Eigen::Vector2f p(x0 + (x1 - x0) * float(i) / float(nx), y0 + (y1 - y0) * float(j) / float(ny));
      mesh.vertices.emplace_back(p.x(), p.y(), height(p));
    }
  mesh.triangles.reserve(2 * std::size_t(nx) * std::size_t(ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      mesh.triangles.emplace_back(a, b, c);
      mesh.triangles.emplace_back(a, c, d);
    }
  return mesh;
}

Mesh raised_strip(const std::vector<Eigen::Vector2f>& polyline, float inner, float outer, float height) {
  Mesh mesh;
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
    const Eigen::Vector2f a = polyline[i], b = polyline[i + 1];
    const Eigen::Vector2f d = (b - a).normalized();
    const Eigen::Vector2f left(-d.y(), d.x());
    const int base = int(mesh.vertices.size());
    for (const auto& p : {a + inner * left, b + inner * left, b + outer * left, a + outer * left}) {
      mesh.vertices.emplace_back(p.x(), p.y(), height);
    }
    for (const auto& p : {a + inner * left, b + inner * left}) mesh.vertices.emplace_back(p.x(), p.y(), 0.f);
    mesh.triangles.emplace_back(base, base + 1, base + 2);  // top
    mesh.triangles.emplace_back(base, base + 2, base + 3);
    mesh.triangles.emplace_back(base + 4, base + 5, base + 1);  // kerb face
    mesh.triangles.emplace_back(base + 4, base + 1, base);
  }
  return mesh;
}

}  // namespace glidr::sim
