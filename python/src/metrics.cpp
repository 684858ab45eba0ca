// The paper's metrics between point sets, and exact 0-dim persistence.
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "metrics/emd.hpp"
#include "metrics/point_metrics.hpp"
#include "topo/persistence_h0.hpp"

namespace glidr::python {
namespace {

/// f(a, b) on two point sets (N, 3), with the GIL released.
template <class F>
auto two_sets(const char* name, F f) {
  return [name, f](const FloatArray& a, const FloatArray& b) {
    const auto pa = to_points3f(a, std::string(name) + " a"), pb = to_points3f(b, std::string(name) + " b");
    py::gil_scoped_release release;
    return f(pa, pb);
  };
}

}  // namespace

void bind_metrics(py::module_& m) {
  m.def("chamfer", two_sets("chamfer", [](const Points3f& a, const Points3f& b) { return metrics::chamfer(a, b); }),
        py::arg("a"), py::arg("b"), "Chamfer distance: squared nearest-neighbour distances summed both ways (exact).");
  m.def("emd",
        two_sets("emd",
                 [](const Points3f& a, const Points3f& b) {
                   if (a.size() != b.size())
                     throw Error("emd: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                 " points (a bijection needs equal sizes)");
                   return metrics::emd(a, b).cost;
                 }),
        py::arg("a"), py::arg("b"),
        "Earth mover's distance: the optimal bijection's summed distances, certified within 1e-4.");
  m.def(
      "jsd",
      [](const FloatArray& a, const FloatArray& b, double cell) {
        if (!(cell > 0)) throw Error("jsd: cell must be positive");
        return two_sets("jsd", [cell](const Points3f& x, const Points3f& y) { return metrics::jsd_voxel(x, y, cell); })(
            a, b);
      },
      py::arg("a"), py::arg("b"), py::arg("cell") = 1.0, "Jensen-Shannon divergence of the voxel occupancies (nats).");
  m.def(
      "mmd",
      [](const FloatArray& a, const FloatArray& b, double sigma) {
        if (!(sigma > 0)) throw Error("mmd: sigma must be positive");
        return two_sets(
            "mmd", [sigma](const Points3f& x, const Points3f& y) { return metrics::mmd_gaussian(x, y, sigma); })(a, b);
      },
      py::arg("a"), py::arg("b"), py::arg("sigma") = 1.0, "Maximum mean discrepancy with a Gaussian kernel.");
  m.def("rmse",
        two_sets("rmse",
                 [](const Points3f& a, const Points3f& b) {
                   if (a.size() != b.size())
                     throw Error("rmse: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                 " points (it pairs them by index)");
                   return metrics::rmse(a, b);
                 }),
        py::arg("a"), py::arg("b"), "RMSE over corresponding points.");
  m.def(
      "persistence_h0",
      [](const FloatArray& points) {
        if (points.ndim() != 2 || points.shape(0) == 0 || points.shape(1) == 0)
          throw Error("persistence_h0: expected points of shape (N, D)");
        for (py::ssize_t i = 0; i < points.size(); ++i)
          if (!std::isfinite(points.data()[i])) throw Error("persistence_h0: the points hold a non-finite value");
        topo::H0Result h0;
        {
          py::gil_scoped_release release;
          h0 = topo::persistence_h0(points.data(), int(points.shape(0)), int(points.shape(1)));
        }
        const auto n = py::ssize_t(h0.pairs.size());
        py::array_t<float> pairs({n, py::ssize_t(2)});
        py::array_t<std::int32_t> edges({n, py::ssize_t(2)});
        for (py::ssize_t k = 0; k < n; ++k) {
          pairs.mutable_at(k, 0) = h0.pairs[std::size_t(k)].birth;
          pairs.mutable_at(k, 1) = h0.pairs[std::size_t(k)].death;
          edges.mutable_at(k, 0) = h0.edges[std::size_t(k)].a;
          edges.mutable_at(k, 1) = h0.edges[std::size_t(k)].b;
        }
        return py::make_tuple(pairs, edges);
      },
      py::arg("points"),
      "Exact 0-dim Vietoris-Rips persistence of points (N, D): (pairs (N-1, 2) birth/death, ascending deaths; edges "
      "(N-1, 2): the "
      "minimum spanning tree edge that kills each class). No copy for float32 C-contiguous input.");
}

}  // namespace glidr::python
