#include "image_options.hpp"

#include "core/error.hpp"

namespace glidr::cli {

data::ImageOptions ImageFlags::resolve() const {
  data::ImageOptions options;
  try {
    options.sensor = data::sensor_profile(sensor);
  } catch (const Error& e) {
    throw CLI::ValidationError("--sensor", e.what());
  }
  if (fov_up != 0 || fov_down != 0) {
    if (options.sensor.rows_from_scan_order) {
      throw CLI::ValidationError("--fov-up/--fov-down",
                                 "'" + sensor + "' takes its rows from the points' order, not a field of view");
    }
    if (!(fov_up > fov_down) || fov_up > 90 || fov_down < -90) {
      throw CLI::ValidationError("--fov-up/--fov-down", "need -90 <= fov-down < fov-up <= 90 degrees");
    }
    options.sensor.fov_up_deg = fov_up;
    options.sensor.fov_down_deg = fov_down;
  }
  if (height < 0 || width < 0) throw CLI::ValidationError("--height/--width", "must be positive");
  try {
    data::check_image_size(height, width);
  } catch (const Error& e) {
    throw CLI::ValidationError("--height/--width", e.what());
  }
  if (col_stride < 1 || beam_stride < 1) throw CLI::ValidationError("--col-stride/--beam-stride", "must be at least 1");
  options.height = height;
  options.width = width;
  options.col_stride = col_stride;
  options.beam_stride = beam_stride;
  return options;
}

void add_image_flags(CLI::App* cmd, const std::shared_ptr<ImageFlags>& flags) {
  cmd->add_option("--sensor", flags->sensor,
                  "Sensor profile: hdl64 (KITTI), hdl64-rings (KITTI, rows from the point order), vlp16, or sim-hdl64 "
                  "(our simulator's scans)")
      ->capture_default_str();
  cmd->add_option("--height", flags->height, "Image rows before striding (default: the sensor's beams)");
  cmd->add_option("--width", flags->width, "Image columns before striding (default 1024)");
  cmd->add_option("--fov-up", flags->fov_up, "Top of the vertical field of view, degrees (default: the sensor's)");
  cmd->add_option("--fov-down", flags->fov_down,
                  "Bottom of the vertical field of view, degrees (default: the sensor's)");
  cmd->add_option("--col-stride", flags->col_stride, "Keep every S-th column (paper: 8)")->capture_default_str();
  cmd->add_option("--beam-stride", flags->beam_stride, "Keep every S-th beam (paper: 4)")->capture_default_str();
}

}  // namespace glidr::cli
