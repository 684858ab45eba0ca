#include "core/node_image.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace glidr {

NodeImage::NodeImage(int h, int w)
    : height(h), width(w), xyz(3 * std::size_t(h) * std::size_t(w), 0.f), valid(std::size_t(h) * std::size_t(w), 0) {}

std::int64_t NodeImage::returns() const { return std::count(valid.begin(), valid.end(), 1); }

NodeImage nodes_from_chw(const float* chw, int height, int width, int beam_stride, int col_stride) {
  if (beam_stride < 1 || col_stride < 1) {
    throw Error("node image: strides must be positive (got " + std::to_string(beam_stride) + " and " +
                std::to_string(col_stride) + ")");
  }
  NodeImage out((height + beam_stride - 1) / beam_stride, (width + col_stride - 1) / col_stride);
  const std::size_t plane = std::size_t(height) * std::size_t(width);
  for (int r = 0; r < out.height; ++r) {
    for (int c = 0; c < out.width; ++c) {
      const std::size_t source = std::size_t(r * beam_stride) * std::size_t(width) + std::size_t(c * col_stride);
      const std::size_t node = std::size_t(r) * std::size_t(out.width) + std::size_t(c);
      const float x = chw[source], y = chw[plane + source], z = chw[2 * plane + source];
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || (x == 0.f && y == 0.f && z == 0.f)) continue;
      out.xyz[3 * node] = x;
      out.xyz[3 * node + 1] = y;
      out.xyz[3 * node + 2] = z;
      out.valid[node] = 1;
    }
  }
  return out;
}

std::vector<float> to_chw(const NodeImage& image) {
  const std::size_t nodes = std::size_t(image.nodes());
  std::vector<float> chw(3 * nodes, 0.f);
  for (std::size_t p = 0; p < nodes; ++p)
    if (image.valid[p])
      for (std::size_t c = 0; c < 3; ++c) chw[c * nodes + p] = image.xyz[3 * p + c];
  return chw;
}

}  // namespace glidr
