#pragma once
// The projection flags shared by `project`, `convert` and later commands.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "data/projection.hpp"

namespace glidr::cli {

struct ImageFlags {
  std::string sensor = "hdl64";
  int height = 0, width = 0, col_stride = 1, beam_stride = 1;
  double fov_up = 0, fov_down = 0;  // degrees; 0 and 0: the sensor's

  /// Validates the flags (CLI::ValidationError, exit 2) and resolves the sensor profile.
  data::ImageOptions resolve() const;
};

void add_image_flags(CLI::App* cmd, const std::shared_ptr<ImageFlags>& flags);

}  // namespace glidr::cli
