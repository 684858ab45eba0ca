#pragma once
// What every network takes and gives (model/network.hpp): its options, its outputs, and the
// conversions between nodes and range images that several of them share.
#include <torch/torch.h>

#include <string>
#include <vector>

namespace glidr::model {

struct NetOptions {
  std::string arch = "glidr";                     // a registered architecture (model/network.hpp: architectures())
  std::vector<int> widths = {64, 128, 256, 512};  // EdgeConv outputs: L_128 after layer 2, L_512 after 4
  std::vector<int> decoder = {256, 128, 64};      // hidden widths of the decoder, then 3
  int k = 20;
  bool residual = false;  // predict offsets from the input (not in the paper)
  /// A fourth output per node: the logit that the static scene has a return at the node's pixel
  /// (not in the paper; it makes a dynamic object in front of the sky "no static point here").
  bool return_head = true;
  int height = 16, width = 128;  // the input range image (N = height * width nodes)
  float scale = 50.f;            // metres per unit of the normalised coordinates
  /// How the network writes a node's point: "xyz", or "polar" as DSLR's release writes a range
  /// image: the point's horizontal range and height, its azimuth its column's (split_node_outputs).
  std::string coordinates = "xyz";
};

/// A network's outputs, in normalised units (metres / scale).
struct NetOutput {
  torch::Tensor xyz;            // [B, N, 3]
  torch::Tensor return_logit;   // [B, N] (with a return head): the static scene has a return
  torch::Tensor embedding_64;   // [B, N, widths[0]] (GLiDR only): the 1st layer's output
  torch::Tensor embedding_128;  // [B, N, widths[1]] (GLiDR only): L_128, the 2nd layer's
  torch::Tensor embedding_512;  // [B, N, widths[3]] (GLiDR only): L_512, the 4th layer's
};

/// The channels a network writes per node: x, y, z and, with a return head, the return logit.
int output_channels(const NetOptions& options);

/// Node outputs y [B, N, 3 or 4] into out.xyz (plus `xyz` [B, N, 3] when options.residual) and
/// out.return_logit. With polar coordinates, y's first three channels are the horizontal range d,
/// the height z and an azimuth offset a, and the point is d (cos phi, sin phi) at height z, phi
/// the centre of its column's azimuth (node p's column p % width, phi = pi (1 - 2 (column + 1/2)
/// / width): data/projection.hpp's column_fraction inverted) plus pi / width tanh(a), within the
/// column.
void split_node_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& options, NetOutput& out);

/// The range-image networks' input: xyz [B, N, 3] (zero where `valid` [B, N] is false) as an
/// image [B, 3, height, width], node p at row p / width, column p % width.
torch::Tensor nodes_as_image(const torch::Tensor& xyz, const torch::Tensor& valid, const NetOptions& options);
/// A range-image network's output image y [B, 3 or 4, height, width] as node outputs
/// (split_node_outputs).
void split_image_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& options, NetOutput& out);

}  // namespace glidr::model
