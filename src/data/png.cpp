#include "data/png.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace glidr::data {
namespace {
// libpng calls back from C: the encoder writes into memory, never throws through libpng, and the
// finished bytes go to disk through AtomicFile afterwards.
void append_to_buffer(png_structp png, png_bytep data, png_size_t length) {
  auto* buffer = static_cast<std::vector<png_byte>*>(png_get_io_ptr(png));
  buffer->insert(buffer->end(), data, data + length);
}
void no_flush(png_structp) {}
}  // namespace

void write_png(const std::filesystem::path& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0) fail(path, "cannot write an empty picture");
  std::vector<png_byte> encoded;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    fail(path, "libpng initialisation failed");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    fail(path, "PNG encoding failed");
  }
  png_set_write_fn(png, &encoded, append_to_buffer, no_flush);
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int row = 0; row < image.height; ++row) {
    auto* bytes =
        const_cast<png_bytep>(reinterpret_cast<const png_byte*>(&image.pixels[std::size_t(row) * image.width]));
    png_write_row(png, bytes);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  AtomicFile file(path);
  file.write(encoded.data(), encoded.size());
  file.commit();
}

Rgb colour_map(float t) {
  // Anchor colours sampled by eye along viridis; linear in between.
  static constexpr float kAnchors[][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  constexpr int kSegments = 4;
  t = std::clamp(std::isfinite(t) ? t : 0.f, 0.f, 1.f) * kSegments;
  const int k = std::min(kSegments - 1, int(t));
  const float f = t - float(k);
  Rgb rgb;
  for (int c = 0; c < 3; ++c)
    rgb[std::size_t(c)] = std::uint8_t(std::lround(kAnchors[k][c] * (1 - f) + kAnchors[k + 1][c] * f));
  return rgb;
}

RgbImage range_image_picture(const RangeImage& image, float max_range, int row_scale) {
  if (row_scale <= 0) row_scale = std::max(1, image.width / (4 * std::max(1, image.height)));
  RgbImage picture(image.width, image.height * row_scale);
  for (int row = 0; row < image.height; ++row) {
    for (int col = 0; col < image.width; ++col) {
      const int pixel = row * image.width + col;
      if (!image.has_return(pixel)) continue;
      const Rgb colour = colour_map(std::sqrt(image.range[pixel] / max_range));
      for (int k = 0; k < row_scale; ++k) picture.at(col, row * row_scale + k) = colour;
    }
  }
  return picture;
}

RgbImage birds_eye_view(const Scan& points, const std::vector<Rgb>& colours, float half_extent, int size, int dot) {
  if (colours.size() != points.size()) throw Error("birds_eye_view: one colour per point needed");
  RgbImage picture(size, size, {255, 255, 255});
  const float scale = float(size) / (2.f * half_extent);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const int row = int((half_extent - p.x) * scale), col = int((half_extent - p.y) * scale);
    for (int dr = 0; dr < dot; ++dr)
      for (int dc = 0; dc < dot; ++dc)
        if (row + dr >= 0 && col + dc >= 0 && row + dr < size && col + dc < size)
          picture.at(col + dc, row + dr) = colours[i];
  }
  return picture;
}

}  // namespace glidr::data
