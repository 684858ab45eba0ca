// GLiDR at inference: Augmenter (the shipped default model unless one is named).
#include <pybind11/stl.h>

#include <pybind11/stl/filesystem.h>
#include <chrono>
#include <cmath>

#include "arrays.hpp"
#include "augment/augmenter.hpp"
#include "augment/default_model.hpp"
#include "augment/slam_points.hpp"

namespace glidr::python {
namespace {

/// What augment() returns; arrays made once, owning their memory.
struct AugmentResult {
  py::array_t<float> points, intensity, masked_points, hybrid_points, input_image, output_image;
  py::array_t<std::uint8_t> mask, empty;
  py::array_t<std::uint32_t> labels;
  double infer_ms = 0;
};

/// float32 (K, 4): x, y, z metres and reflectance.
py::array_t<float> xyzi(const Scan& scan) {
  std::vector<float> values;
  for (const auto& p : scan) values.insert(values.end(), {p.x, p.y, p.z, p.intensity});
  return owned<float>({py::ssize_t(scan.size()), 4}, values.data());
}

AugmentResult to_result(const augment::Augmented& a) {
  AugmentResult r;
  r.masked_points = xyzi(augment::slam_points(a, augment::SlamPoints::Masked));
  r.hybrid_points = xyzi(augment::slam_points(a, augment::SlamPoints::Hybrid));
  const auto n = py::ssize_t(a.points.size());
  std::vector<float> xyz, intensity;
  for (const auto& p : a.points) {
    xyz.insert(xyz.end(), {p.x, p.y, p.z});
    intensity.push_back(p.intensity);
  }
  r.points = owned<float>({n, 3}, xyz.data());
  r.intensity = owned<float>({n}, intensity.data());
  const int h = a.input.height, w = a.input.width;
  r.input_image = owned<float>({3, h, w}, to_chw(a.input).data());
  r.output_image = owned<float>({3, h, w}, to_chw(a.output).data());
  r.empty = owned<std::uint8_t>({h, w}, a.empty.data());
  const auto& labels = a.mask.labels;
  r.labels = owned<std::uint32_t>({py::ssize_t(labels.size())}, labels.data());
  std::vector<std::uint8_t> dynamic(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) dynamic[i] = labels[i] == mask::kDynamicLabel;
  r.mask = owned<std::uint8_t>({py::ssize_t(dynamic.size())}, dynamic.data());
  r.infer_ms = a.infer_ms;
  return r;
}

std::unique_ptr<augment::Augmenter> make_augmenter(std::optional<std::filesystem::path> model, int threads, float tau,
                                                   const std::string& sensor, const std::string& mask_support,
                                                   const std::string& mask_objects, float mask_voxel) {
  if (threads < 0) throw Error("Augmenter: threads must not be negative");
  if (!(std::isfinite(tau) && tau > 0)) throw Error("Augmenter: tau must be a finite number > 0");
  augment::AugmentOptions options;
  options.threads = threads;
  options.mask.tau = tau;
  options.mask.input_support = mask::input_support_from_name(mask_support);
  options.mask.objects.rule = mask::object_rule_from_name(mask_objects);
  options.mask.objects.voxel = mask::object_voxel(mask_voxel, "Augmenter: mask_voxel");
  options.image.sensor = data::sensor_profile(sensor);
  const auto path = model ? *model : augment::default_model();
  py::gil_scoped_release release;
  return std::make_unique<augment::Augmenter>(path, options);
}

/// One scan through the network; `what` names it in the errors (a scan with no point in the image).
AugmentResult augment_one(augment::Augmenter& self, const FloatArray& points, const std::string& what) {
  const Scan scan = to_scan(points, what);
  augment::Augmented a;
  {
    py::gil_scoped_release release;
    a = naming(what, [&] { return self.raw_scan(scan); });
  }
  if (a.input.returns() == 0) throw Error(what + ": no point of the scan falls in the network's image");
  return to_result(a);
}

}  // namespace

void bind_augment(py::module_& m) {
  py::class_<AugmentResult>(m, "AugmentResult", "One augmented scan.")
      .def_readonly("points", &AugmentResult::points, "float32 (M, 3): the augmented static scan, metres.")
      .def_readonly("intensity", &AugmentResult::intensity,
                    "float32 (M,): the input's reflectance at each point's pixel.")
      .def_readonly("masked_points", &AugmentResult::masked_points,
                    "float32 (K, 4): the sparse input's points the mask calls static, with reflectance (the SLAM input "
                    "`glidr augment` writes by default).")
      .def_readonly("hybrid_points", &AugmentResult::hybrid_points,
                    "float32 (K, 4): the masked points and the network's where the input is dynamic.")
      .def_readonly("mask", &AugmentResult::mask, "uint8 (N,): 1 where the input point is dynamic.")
      .def_readonly("labels", &AugmentResult::labels,
                    "uint32 (N,): the mask in the .label encoding (9 static, 251 dynamic, 0 unlabelled).")
      .def_readonly("input_image", &AugmentResult::input_image, "float32 (3, h, w): the network's input image.")
      .def_readonly("output_image", &AugmentResult::output_image,
                    "float32 (3, h, w): the augmented static scan as an image (zeros: no point).")
      .def_readonly("empty", &AugmentResult::empty,
                    "uint8 (h, w): input returns the network says have no static return.")
      .def_readonly("infer_ms", &AugmentResult::infer_ms);

  py::class_<augment::Augmenter>(m, "Augmenter",
                                 "GLiDR at inference: a raw scan in, the augmented static scan and the mask out.")
      .def(py::init(&make_augmenter), py::arg("model") = py::none(), py::arg("threads") = 0,
           py::arg("tau") = mask::MaskOptions{}.tau, py::arg("sensor") = augment::AugmentOptions{}.image.sensor.name,
           py::arg("mask_support") = mask::input_support_name(mask::MaskOptions{}.input_support),
           py::arg("mask_objects") = mask::object_rule_name(mask::ObjectVoteOptions{}.rule),
           py::arg("mask_voxel") = mask::ObjectVoteOptions{}.voxel,
           "model: a checkpoint or an ensemble manifest (.json; default: $GLIDR_MODEL, else the shipped "
           "models/glidr-sparse-town/model.pt); threads: 0 for all "
           "cores; tau: the mask threshold (metres along the ray); sensor: hdl64-rings (KITTI's raw scans, rows from "
           "the point order: points in their recorded order), hdl64 (rows by elevation), vlp16 or sim-hdl64; "
           "mask_support: input (a "
           "point is dynamic only where the network's input is dynamic too) or none; mask_objects: vote (each object "
           "of the non-ground "
           "points is dynamic as a whole if most of its points are and it is shaped like a road vehicle, else static), "
           "shape (every "
           "object shaped like a road vehicle and a metre tall is dynamic: no network, a baseline) or none; "
           "mask_voxel: metres, the "
           "voxels that join "
           "an object's points (for 64 beams).")
      .def_property_readonly("height", &augment::Augmenter::height)
      .def_property_readonly("width", &augment::Augmenter::width)
      .def(
          "augment",
          [](augment::Augmenter& self, const FloatArray& points) {
            return augment_one(self, points, "augment points");
          },
          py::arg("points"), "Augments one scan, points (N, 3) or (N, 4).")
      .def(
          "augment_batch",
          [](augment::Augmenter& self, const std::vector<FloatArray>& scans) {
            std::vector<AugmentResult> out;
            for (std::size_t i = 0; i < scans.size(); ++i)
              out.push_back(augment_one(self, scans[i], "augment_batch scan " + std::to_string(i)));
            return out;
          },
          py::arg("scans"), "Augments each scan of a list.")
      .def(
          "_raw_scan_ms",
          [](augment::Augmenter& self, const FloatArray& points) {
            const Scan scan = to_scan(points, "_raw_scan_ms points");
            py::gil_scoped_release release;
            const auto start = std::chrono::steady_clock::now();
            self.raw_scan(scan);
            return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
          },
          py::arg("points"),
          "For glidr bench: milliseconds of the C++ call under augment(), without Python around it.");
}

}  // namespace glidr::python
