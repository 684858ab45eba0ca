#pragma once
// The network's view of a range image: its pixels as graph nodes, row-major (node p = row * width
// + column), each with x, y, z in metres and whether it holds a return. The one cut from an image
// to nodes (every beam_stride-th row and col_stride-th column, from row and column 0: the paper's
// sparsification) lives here; data/projection.hpp turns a RangeImage into one.
#include <cstdint>
#include <vector>

namespace glidr {

/// Non-owning: one node image inside a larger buffer (a batch, an output).
struct NodeImageView {
  const float* xyz = nullptr;           // [height * width, 3] metres
  const std::uint8_t* valid = nullptr;  // [height * width]: 1 where the node holds a point
  int height = 0, width = 0;
  std::int64_t nodes() const { return std::int64_t(height) * width; }
};

struct NodeImage {
  int height = 0, width = 0;
  std::vector<float> xyz;           // [height * width, 3] metres; zeros where there is no return
  std::vector<std::uint8_t> valid;  // [height * width]: 1 where there is a return

  NodeImage() = default;
  NodeImage(int height, int width);  // every node without a return
  std::int64_t nodes() const { return std::int64_t(height) * width; }
  std::int64_t returns() const;
  NodeImageView view() const { return {xyz.data(), valid.data(), height, width}; }
};

/// The nodes of a [3, H, W] x, y, z array (the authors' layout) at every `beam_stride`-th row and
/// `col_stride`-th column: a pixel is a return when its coordinates are finite and not all zero
/// (anything else becomes a node without one, at the origin). Throws Error for strides < 1.
NodeImage nodes_from_chw(const float* chw, int height, int width, int beam_stride = 1, int col_stride = 1);

/// [3, height, width] x, y, z; zeros at nodes without a return.
std::vector<float> to_chw(const NodeImage& image);

}  // namespace glidr
