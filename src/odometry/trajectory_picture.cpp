#include "odometry/trajectory_picture.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "data/chart.hpp"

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
        if (x + dx >= 0 && x + dx < image.width && y + dy >= 0 && y + dy < image.height)
          image.at(x + dx, y + dy) = colour;
      }
    }
  }
}

/// World x-y to picture pixels: seen from above with x up the picture and y to the left
/// (data::birds_eye_view's convention), equal scales, a 5 % margin, at least 1 m across, in the
/// picture below its top `top` pixels (the title and legend's band, kept clear of the paths).
struct PictureFrame {
  double scale = 1, cx = 0, cy = 0;
  int size = 0, top = 0;
  PictureFrame(const std::vector<const Trajectory*>& trajectories, int picture_size, int legend_top)
      : size(picture_size), top(std::min(legend_top, picture_size / 2)) {
    double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
    for (const Trajectory* t : trajectories) {
      if (!t) continue;
      for (const Eigen::Matrix4d& T : *t) {
        min_x = std::min(min_x, T(0, 3));
        max_x = std::max(max_x, T(0, 3));
        min_y = std::min(min_y, T(1, 3));
        max_y = std::max(max_y, T(1, 3));
      }
    }
    const double span = std::max({max_x - min_x, max_y - min_y, 1.0});
    scale = 0.9 * (size - top - 2) / span;
    cx = 0.5 * (min_x + max_x);
    cy = 0.5 * (min_y + max_y);
  }
  double px(const Eigen::Matrix4d& T) const { return 0.5 * size - scale * (T(1, 3) - cy); }
  double py(const Eigen::Matrix4d& T) const { return top + 0.5 * (size - top) - scale * (T(0, 3) - cx); }
};

void draw_ground_truth(data::RgbImage& image, const PictureFrame& f, const Trajectory* ground_truth) {
  if (!ground_truth) return;
  for (std::size_t i = 1; i < ground_truth->size(); ++i) {
    const auto &a = (*ground_truth)[i - 1], &b = (*ground_truth)[i];
    draw_segment(image, f.px(a), f.py(a), f.px(b), f.py(b), {150, 150, 150}, 6);  // wider: shows beside the estimate
  }
}

void draw_start(data::RgbImage& image, const PictureFrame& f, const Eigen::Matrix4d& T) {
  const int sx = int(f.px(T)), sy = int(f.py(T));
  for (int dy = -4; dy <= 4; ++dy) {
    for (int dx = -4; dx <= 4; ++dx) {
      if (sx + dx >= 0 && sx + dx < f.size && sy + dy >= 0 && sy + dy < f.size) image.at(sx + dx, sy + dy) = {0, 0, 0};
    }
  }
}

}  // namespace

data::RgbImage trajectory_picture(const Trajectory& estimate, const Trajectory* ground_truth, const std::string& title,
                                  int size) {
  if (size < 16) throw Error("trajectory_picture: size must be at least 16 pixels");
  data::RgbImage image(size, size, {255, 255, 255});
  if (estimate.empty()) return image;
  const PictureFrame f({&estimate, ground_truth}, size, ground_truth ? 62 : 46);
  draw_ground_truth(image, f, ground_truth);
  for (std::size_t i = 1; i < estimate.size(); ++i) {
    const float t = float(i) / float(estimate.size());
    draw_segment(image, f.px(estimate[i - 1]), f.py(estimate[i - 1]), f.px(estimate[i]), f.py(estimate[i]),
                 data::colour_map(0.7f * t), 2);  // 0.7: stop at green, yellow is faint on white
  }
  draw_start(image, f, estimate[0]);
  data::draw_text(image, 10, 10, title, {0, 0, 0}, 2);
  data::draw_text(image, 10, 30, "estimate (first frame blue, last green)", data::colour_map(0.35f), 2);
  if (ground_truth) data::draw_text(image, 10, 46, "ground truth", {150, 150, 150}, 2);
  return image;
}

data::RgbImage trajectories_picture(const std::vector<NamedTrajectory>& estimates, const Trajectory* ground_truth,
                                    const std::string& title, int size, const std::string& reference) {
  if (size < 64) throw Error("trajectories_picture: size must be at least 64 pixels");
  data::RgbImage image(size, size, {255, 255, 255});
  std::vector<const Trajectory*> all = {ground_truth};
  for (const auto& e : estimates) all.push_back(&e.poses);
  const PictureFrame f(all, size, 30 + 16 * int(estimates.size() + (ground_truth ? 1 : 0)));
  draw_ground_truth(image, f, ground_truth);
  for (std::size_t k = 0; k < estimates.size(); ++k) {
    const auto& poses = estimates[k].poses;
    for (std::size_t i = 1; i < poses.size(); ++i) {
      draw_segment(image, f.px(poses[i - 1]), f.py(poses[i - 1]), f.px(poses[i]), f.py(poses[i]), estimates[k].colour,
                   2);
    }
    data::draw_text(image, 10, 30 + 16 * int(k), estimates[k].name, estimates[k].colour, 2);
  }
  data::draw_text(image, 10, 10, title, {0, 0, 0}, 2);
  if (ground_truth) data::draw_text(image, 10, 30 + 16 * int(estimates.size()), reference, {150, 150, 150}, 2);
  if (!estimates.empty() && !estimates[0].poses.empty()) draw_start(image, f, estimates[0].poses[0]);
  return image;
}

}  // namespace glidr::odometry
