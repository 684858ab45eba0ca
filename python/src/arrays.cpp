#include "arrays.hpp"

#include <cmath>

namespace glidr::python {

Scan to_scan(const FloatArray& points, const std::string& what, bool finite) {
  if (points.ndim() != 2 || (points.shape(1) != 3 && points.shape(1) != 4)) {
    throw Error(what + ": expected points of shape (N, 3) or (N, 4), got " + std::to_string(points.ndim()) +
                " dimensions" + (points.ndim() == 2 ? " (N, " + std::to_string(points.shape(1)) + ")" : ""));
  }
  if (points.shape(0) == 0) throw Error(what + ": no points (an empty array)");
  const auto n = std::size_t(points.shape(0)), columns = std::size_t(points.shape(1));
  const float* p = points.data();
  Scan scan(n);
  for (std::size_t i = 0; i < n; ++i, p += columns) {
    scan[i] = {p[0], p[1], p[2], columns == 4 ? p[3] : 0.f};
    if (finite && !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) {
      throw Error(what + ": point " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  return scan;
}

Points3f to_points3f(const FloatArray& points, const std::string& what) {
  const Scan scan = to_scan(points, what, true);
  Points3f out;
  out.reserve(scan.size());
  for (const auto& p : scan) out.emplace_back(p.x, p.y, p.z);
  return out;
}

py::array_t<float> from_scan(const Scan& scan) {
  return owned<float>({py::ssize_t(scan.size()), 4}, reinterpret_cast<const float*>(scan.data()));
}

py::array_t<double> from_poses(const std::vector<Eigen::Matrix4d>& poses) {
  py::array_t<double> out({py::ssize_t(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  double* d = out.mutable_data();
  for (const auto& T : poses)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) *d++ = T(r, c);
  return out;
}

std::vector<Eigen::Matrix4d> to_poses(const DoubleArray& poses, const std::string& what) {
  if (poses.ndim() != 3 || poses.shape(1) != 4 || poses.shape(2) != 4)
    throw Error(what + ": expected poses of shape (F, 4, 4)");
  std::vector<Eigen::Matrix4d> out(std::size_t(poses.shape(0)));
  const double* d = poses.data();
  for (auto& T : out)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        if (!std::isfinite(*d)) throw Error(what + ": a pose holds a non-finite value");
        T(r, c) = *d++;
      }
  return out;
}

}  // namespace glidr::python
