#include "odometry/trajectory_picture.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace glidr::odometry {
namespace {

/// Draws a segment `width` pixels wide from (x0, y0) to (x1, y1), pixel coordinates.
void draw_segment(data::RgbImage& image, double x0, double y0, double x1, double y1, const data::Rgb& colour,
                  int width) {
  const int steps = std::max(1, int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))));
  for (int s = 0; s <= steps; ++s) {
    const double f = double(s) / steps;
    const int x = int(std::lround(x0 + f * (x1 - x0))), y = int(std::lround(y0 + f * (y1 - y0)));
    for (int dy = -width / 2; dy < width - width / 2; ++dy) {
      for (int dx = -width / 2; dx < width - width / 2; ++dx) {
        if (x + dx >= 0 && x + dx < image.width && y + dy >= 0 && y + dy < image.height) image.at(x + dx, y + dy) = colour;
      }
    }
  }
}

}  // namespace

data::RgbImage trajectory_picture(const Trajectory& estimate, const Trajectory* ground_truth, int size) {
  if (size < 16) throw std::invalid_argument("trajectory_picture: size must be at least 16 pixels");
  data::RgbImage image(size, size, {255, 255, 255});
  if (estimate.empty()) return image;
  double min_x = estimate[0](0, 3), max_x = min_x, min_y = estimate[0](1, 3), max_y = min_y;
  for (const Trajectory* t : {&estimate, ground_truth}) {
    if (!t) continue;
    for (const Eigen::Matrix4d& T : *t) {
      min_x = std::min(min_x, T(0, 3));
      max_x = std::max(max_x, T(0, 3));
      min_y = std::min(min_y, T(1, 3));
      max_y = std::max(max_y, T(1, 3));
    }
  }
  const double span = std::max({max_x - min_x, max_y - min_y, 1.0});  // at least 1 m across
  const double scale = 0.9 * (size - 2) / span, cx = 0.5 * (min_x + max_x), cy = 0.5 * (min_y + max_y);
  // Seen from above with x up the picture and y to the left (data::birds_eye_view's convention).
  const auto px = [&](const Eigen::Matrix4d& T) { return 0.5 * size - scale * (T(1, 3) - cy); };
  const auto py = [&](const Eigen::Matrix4d& T) { return 0.5 * size - scale * (T(0, 3) - cx); };

  if (ground_truth) {
    for (std::size_t i = 1; i < ground_truth->size(); ++i) {
      const auto &a = (*ground_truth)[i - 1], &b = (*ground_truth)[i];
      draw_segment(image, px(a), py(a), px(b), py(b), {150, 150, 150}, 6);  // wider: shows beside the estimate
    }
  }
  for (std::size_t i = 1; i < estimate.size(); ++i) {
    const float t = float(i) / float(estimate.size());
    draw_segment(image, px(estimate[i - 1]), py(estimate[i - 1]), px(estimate[i]), py(estimate[i]),
                 data::colour_map(0.7f * t), 2);  // 0.7: stop at green, yellow is faint on white
  }
  const int sx = int(px(estimate[0])), sy = int(py(estimate[0]));
  for (int dy = -4; dy <= 4; ++dy) {
    for (int dx = -4; dx <= 4; ++dx) {
      if (sx + dx >= 0 && sx + dx < size && sy + dy >= 0 && sy + dy < size) image.at(sx + dx, sy + dy) = {0, 0, 0};
    }
  }
  return image;
}

}  // namespace glidr::odometry
