#pragma once
// PNG pictures: an RGB canvas, a perceptual colour map, and the range-image picture.
#include <filesystem>
#include <vector>

#include "data/ply.hpp"
#include "data/projection.hpp"

namespace glidr::data {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<Rgb> pixels;  // row-major [height * width]

  RgbImage(int w, int h, Rgb background = {0, 0, 0}) : width(w), height(h), pixels(std::size_t(w) * h, background) {}
  Rgb& at(int col, int row) { return pixels[std::size_t(row) * width + col]; }
};

/// Writes 8-bit RGB PNG atomically.
void write_png(const std::filesystem::path& path, const RgbImage& image);

/// A perceptually ordered colour for t in [0, 1] (dark blue -> green -> yellow, viridis-like).
Rgb colour_map(float t);

/// The range image as a picture: colour by range (0 to `max_range` metres), black where there
/// is no return; each row is drawn `row_scale` pixels tall (0: chosen so the picture is about
/// a quarter as tall as wide).
RgbImage range_image_picture(const RangeImage& image, float max_range = 50.f, int row_scale = 0);

/// A bird's-eye view (x up the picture, y to the left, as seen from above the sensor) of the
/// points within +-`half_extent` metres, `size` x `size` pixels, each point drawn in its colour as
/// a `dot` x `dot` square.
RgbImage birds_eye_view(const Scan& points, const std::vector<Rgb>& colours, float half_extent = 50.f, int size = 800,
                        int dot = 1);

}  // namespace glidr::data
