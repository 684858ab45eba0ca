// The glidr Python module: the library's I/O, projection, augmentation, odometry, metrics and H0
// over NumPy arrays. glidr::IoError becomes OSError and every other glidr::Error ValueError, each
// with the one-line message the command prints.
#include "arrays.hpp"

namespace glidr::python {
void bind_io(py::module_& m);
void bind_augment(py::module_& m);
void bind_odometry(py::module_& m);
void bind_metrics(py::module_& m);
}  // namespace glidr::python

PYBIND11_MODULE(_glidr, m) {
  namespace py = pybind11;
  m.doc() = "GLiDR (CVPR 2024) in C++: static LiDAR scan augmentation with topological graph networks.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const glidr::IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const glidr::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  glidr::python::bind_io(m);
  glidr::python::bind_augment(m);
  glidr::python::bind_odometry(m);
  glidr::python::bind_metrics(m);
}
