#pragma once
// NumPy at the module's edge: arrays in, checked (shape, dtype, finite values) and converted
// once into the library's containers; results out as arrays that own their memory.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/points.hpp"

namespace glidr::python {

namespace py = pybind11;

/// float32, C order: the layout every input is read in (no copy when it already is).
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An array of `shape` owning a copy of `data`.
template <class T>
py::array_t<T> owned(const std::vector<py::ssize_t>& shape, const T* data) {
  py::array_t<T> out(shape);
  if (out.size() > 0) std::copy(data, data + out.size(), out.mutable_data());
  return out;
}

/// Points [N, 3] (x, y, z) or [N, 4] (with intensity) as a Scan; `what` names the argument in
/// errors. Empty arrays and arrays of any other shape are refused; non-finite rows are kept (the
/// projection drops and counts them) unless `finite` asks for every coordinate to be finite.
Scan to_scan(const FloatArray& points, const std::string& what, bool finite = false);
/// Points [N, 3] as Points3f, every coordinate finite, N >= 1.
Points3f to_points3f(const FloatArray& points, const std::string& what);
/// A Scan as [N, 4] float32.
py::array_t<float> from_scan(const Scan& scan);
/// 4 x 4 matrices [F, 4, 4] float64 and back.
py::array_t<double> from_poses(const std::vector<Eigen::Matrix4d>& poses);
std::vector<Eigen::Matrix4d> to_poses(const DoubleArray& poses, const std::string& what);

}  // namespace glidr::python
