// KISS-ICP-class odometry and trajectory errors.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <pybind11/stl/filesystem.h>
#include "arrays.hpp"

#include "data/sequence.hpp"
#include "odometry/pipeline.hpp"
#include "odometry/sequence_runner.hpp"
#include "odometry/trajectory_metrics.hpp"

namespace glidr::python {
namespace {

odometry::OdometryOptions make_options(double max_range, double min_range, std::optional<double> voxel_size,
                                       bool deskew) {
  odometry::OdometryOptions o;
  o.max_range = max_range;
  o.min_range = min_range;
  o.voxel_size = voxel_size ? *voxel_size : max_range / 100.0;
  o.deskew = deskew;
  o.validate();
  return o;
}

}  // namespace

void bind_odometry(py::module_& m) {
  py::class_<odometry::OdometryPipeline>(m, "Odometry", "KISS-ICP-class LiDAR odometry: register scans in order.")
      .def(py::init([](double max_range, double min_range, std::optional<double> voxel_size, bool deskew) {
             return odometry::OdometryPipeline(make_options(max_range, min_range, voxel_size, deskew));
           }),
           py::arg("max_range") = 100.0, py::arg("min_range") = 5.0, py::arg("voxel_size") = py::none(),
           py::arg("deskew") = false, "Ranges in metres; voxel_size defaults to max_range / 100, as `glidr odometry`.")
      .def(
          "register_frame",
          [](odometry::OdometryPipeline& self, const FloatArray& points) -> Eigen::Matrix4d {
            const Scan scan = to_scan(points, "register_frame points");
            py::gil_scoped_release release;
            return self.register_frame(scan).T_world_lidar;
          },
          py::arg("points"), "Registers the next scan (N, 3|4), LiDAR frame; returns its pose T_world_lidar (4, 4).")
      .def_property_readonly(
          "poses", [](const odometry::OdometryPipeline& self) { return from_poses(self.poses()); },
          "float64 (F, 4, 4): T_world_lidar of every frame so far.");

  m.def(
      "ground_truth",
      [](const std::filesystem::path& sequence, std::optional<std::filesystem::path> poses) {
        return from_poses(
            odometry::load_ground_truth(data::open_sequence(sequence), poses ? *poses : std::filesystem::path()).poses);
      },
      py::arg("sequence"), py::arg("poses") = py::none(),
      "A sequence's ground truth as T_world_lidar (F, 4, 4): `poses` or its poses.txt, KITTI camera poses converted "
      "with calib.txt's "
      "Tr (as `glidr odometry` does); empty when there is none.");
  m.def(
      "ate",
      [](const DoubleArray& estimate, const DoubleArray& truth) {
        const auto e =
            odometry::absolute_trajectory_error(to_poses(estimate, "ate estimate"), to_poses(truth, "ate truth"));
        return py::dict(py::arg("rmse_m") = e.rmse_m, py::arg("mean_m") = e.mean_m, py::arg("max_m") = e.max_m,
                        py::arg("T_gt_estimate") = Eigen::Matrix4d(e.T_gt_estimate));
      },
      py::arg("estimate"), py::arg("truth"),
      "ATE: Umeyama SE(3) alignment, then the RMSE of the position errors (metres).");
  m.def(
      "rpe",
      [](const DoubleArray& estimate, const DoubleArray& truth, std::size_t delta) {
        if (delta < 1) throw Error("rpe: delta must be at least 1 frame");
        const auto e =
            odometry::relative_pose_error(to_poses(estimate, "rpe estimate"), to_poses(truth, "rpe truth"), delta);
        return py::dict(py::arg("trans_rmse_m") = e.trans_rmse_m, py::arg("rot_rmse_deg") = e.rot_rmse_deg,
                        py::arg("pairs") = e.pairs);
      },
      py::arg("estimate"), py::arg("truth"), py::arg("delta") = 1,
      "RPE over `delta` frames: translation (m) and rotation (deg) RMSE.");
  m.def(
      "kitti_errors",
      [](const DoubleArray& estimate, const DoubleArray& truth) {
        const auto e = odometry::kitti_segment_errors(to_poses(estimate, "kitti_errors estimate"),
                                                      to_poses(truth, "kitti_errors truth"));
        return py::dict(py::arg("t_err_pct") = e.t_err_pct, py::arg("r_err_deg_per_100m") = e.r_err_deg_per_100m,
                        py::arg("segments") = e.segments);
      },
      py::arg("estimate"), py::arg("truth"), "KITTI devkit segment errors (100-800 m): % and deg / 100 m.");
}

}  // namespace glidr::python
