// Files and range images: KITTI scans, labels and poses, NumPy arrays, PLY, the projection.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "arrays.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pcd.hpp"
#include "data/ply.hpp"
#include "data/projection.hpp"

namespace glidr::python {
namespace {

py::array npy_to_array(const data::NpyArray& a) {
  std::vector<py::ssize_t> shape(a.shape.begin(), a.shape.end());
  auto make = [&](auto tag) {
    using T = decltype(tag);
    return py::array(owned<T>(shape, reinterpret_cast<const T*>(a.bytes.data())));
  };
  switch (a.dtype) {
    case data::DType::Float32:
      return make(float{});
    case data::DType::Float64:
      return make(double{});
    case data::DType::UInt8:
      return make(std::uint8_t{});
    case data::DType::Int32:
      return make(std::int32_t{});
    case data::DType::UInt32:
      return make(std::uint32_t{});
  }
  throw Error("read_npy: unknown dtype");
}

void write_npy_array(const std::filesystem::path& path, const py::array& array) {
  const std::vector<std::size_t> shape(array.shape(), array.shape() + array.ndim());
  auto write = [&](auto tag) {
    using T = decltype(tag);
    const auto c = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array);
    data::write_npy(path, data::dtype_of<T>(), shape, c.data());
  };
  const auto dtype = array.dtype();
  if (dtype.is(py::dtype::of<float>())) return write(float{});
  if (dtype.is(py::dtype::of<double>())) return write(double{});
  if (dtype.is(py::dtype::of<std::uint8_t>())) return write(std::uint8_t{});
  if (dtype.is(py::dtype::of<std::int32_t>())) return write(std::int32_t{});
  if (dtype.is(py::dtype::of<std::uint32_t>())) return write(std::uint32_t{});
  throw Error(path.string() + ": cannot write dtype " + py::str(py::object(dtype)).cast<std::string>() +
              " (float32, float64, uint8, int32 or uint32)");
}

/// [H, W] of one channel of a range image.
template <class T>
py::array_t<T> plane(const data::RangeImage& image, const std::vector<T>& channel) {
  return owned<T>({image.height, image.width}, channel.data());
}

data::RangeImage image_from(const py::object& image) {
  if (py::isinstance<data::RangeImage>(image)) return image.cast<data::RangeImage>();
  const auto xyz = FloatArray::ensure(image);
  if (!xyz || xyz.ndim() != 3 || xyz.shape(0) != 3)
    throw Error("sparsify: expected a RangeImage or an (3, H, W) x, y, z array");
  return data::from_xyz_chw(xyz.data(), int(xyz.shape(1)), int(xyz.shape(2)));
}

}  // namespace

void bind_io(py::module_& m) {
  m.def(
      "read_bin", [](const std::filesystem::path& path) { return from_scan(data::read_bin(path)); }, py::arg("path"),
      "A KITTI .bin scan as float32 (N, 4): x, y, z in metres (LiDAR frame), reflectance.");
  m.def(
      "read_pcd", [](const std::filesystem::path& path) { return from_scan(data::read_pcd(path)); }, py::arg("path"),
      "A PCD file (ascii, binary or binary_compressed) as float32 (N, 4): x, y, z and intensity (0 where it has "
      "none).");
  m.def(
      "write_pcd",
      [](const std::filesystem::path& path, const FloatArray& points) {
        data::write_pcd(path, to_scan(points, "write_pcd points"));
      },
      py::arg("path"), py::arg("points"), "Writes (N, 4) or (N, 3) float32 points as binary PCD (atomically).");
  m.def(
      "read_label",
      [](const std::filesystem::path& path) {
        const auto labels = data::read_labels(path);
        return owned<std::uint32_t>({py::ssize_t(labels.size())}, labels.data());
      },
      py::arg("path"),
      "A SemanticKITTI .label file as uint32 (N,): class id in the low 16 bits, instance id in the high 16.");
  m.def(
      "read_poses", [](const std::filesystem::path& path) { return from_poses(data::read_poses(path)); },
      py::arg("path"), "A KITTI poses.txt as float64 (F, 4, 4).");
  m.def(
      "read_npy", [](const std::filesystem::path& path) { return npy_to_array(data::read_npy(path)); }, py::arg("path"),
      "A .npy array (float32, float64, uint8, int32 or uint32; versions 1-3, C or Fortran order), in C order.");
  m.def("write_npy", &write_npy_array, py::arg("path"), py::arg("array"), "Writes an array as .npy (atomically).");
  m.def(
      "write_ply",
      [](const std::filesystem::path& path, const FloatArray& points,
         std::optional<py::array_t<std::uint32_t, py::array::c_style | py::array::forcecast>> labels) {
        const Scan scan = to_scan(points, "write_ply points");
        std::vector<std::uint32_t> l;
        data::PlyOptions options;
        options.intensity = points.shape(1) == 4;
        if (labels) {
          if (labels->ndim() != 1 || std::size_t(labels->shape(0)) != scan.size())
            throw Error(path.string() + ": " + std::to_string(labels->size()) + " labels for " +
                        std::to_string(scan.size()) + " points");
          l.assign(labels->data(), labels->data() + labels->size());
          options.labels = &l;
        }
        data::write_ply(path, scan, options);
      },
      py::arg("path"), py::arg("points"), py::arg("labels") = py::none(),
      "Writes points (N, 3) or (N, 4) as binary PLY, with uint32 labels (N,) when given.");

  py::class_<data::RangeImage>(m, "RangeImage",
                               "A range image: row 0 is the top beam, the centre column looks along +x.")
      .def_readonly("height", &data::RangeImage::height)
      .def_readonly("width", &data::RangeImage::width)
      .def_property_readonly(
          "xyz",
          [](const data::RangeImage& r) {
            const auto chw = data::to_xyz_chw(r);
            return owned<float>({3, r.height, r.width}, chw.data());
          },
          "float32 (3, H, W) x, y, z in metres; zeros where there is no return.")
      .def_property_readonly(
          "range", [](const data::RangeImage& r) { return plane(r, r.range); }, "float32 (H, W) metres.")
      .def_property_readonly(
          "intensity", [](const data::RangeImage& r) { return plane(r, r.intensity); }, "float32 (H, W).")
      .def_property_readonly(
          "point_index", [](const data::RangeImage& r) { return plane(r, r.point_index); },
          "int32 (H, W): the input point that won the pixel; -1 where there is no return.")
      .def_property_readonly(
          "label", [](const data::RangeImage& r) { return plane(r, r.label); }, "uint32 (H, W) the winners' labels.")
      .def("returns", &data::RangeImage::returns, "Pixels with a return.");

  m.def(
      "project",
      [](const FloatArray& points, const std::string& sensor, int height, int width,
         std::optional<py::array_t<std::uint32_t, py::array::c_style | py::array::forcecast>> labels) {
        const Scan scan = to_scan(points, "project points");
        std::vector<std::uint32_t> l;
        if (labels) {
          if (labels->ndim() != 1 || std::size_t(labels->shape(0)) != scan.size())
            throw Error("project: " + std::to_string(labels->size()) + " labels for " + std::to_string(scan.size()) +
                        " points");
          l.assign(labels->data(), labels->data() + labels->size());
        }
        if (height < 0 || width < 0) throw Error("project: height and width must not be negative");
        const auto profile = data::sensor_profile(sensor);
        py::gil_scoped_release release;
        auto projection = data::project(scan, labels ? &l : nullptr, profile, height, width);
        if (projection.image.returns() == 0) throw Error("project: no point of the scan falls in the image");
        return projection.image;
      },
      py::arg("points"), py::arg("sensor") = "hdl64", py::arg("height") = 0, py::arg("width") = 0,
      py::arg("labels") = py::none(),
      "Spherical projection of points (N, 3|4) onto the sensor's H x W image (0: the sensor's size); the nearest point "
      "wins a pixel.");
  m.def(
      "sparsify",
      [](const py::object& image, int beam_stride, int col_stride) {
        return data::sparsify(image_from(image), beam_stride, col_stride);
      },
      py::arg("image"), py::arg("beam_stride") = data::kSparseBeamStride,
      py::arg("col_stride") = data::kSparseColStride,
      "Every beam_stride-th row and col_stride-th column of a RangeImage or a (3, H, W) array (the paper's 4 and 8: 16 "
      "x 128).");
}

}  // namespace glidr::python
