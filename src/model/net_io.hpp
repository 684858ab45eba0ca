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
  /// What a range-image network (cnn, dslr, moves) reads: "xyz", each pixel's x, y, z (zeros where
  /// empty), or "filled-polar" as DSLR's and MOVES' releases read a scan (utils512.py: to_polar,
  /// remove_zeros): each pixel's horizontal range and height, every empty pixel filled from its
  /// farthest neighbour by repeated 5 x 5 max-pooling, so the encoder never sees an empty pixel.
  std::string input = "xyz";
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

/// The channels of a range-image network's input image: 3 (x, y, z) or 2 (range, height).
int input_channels(const NetOptions& options);

/// The range-image networks' input: xyz [B, N, 3] (zero where `valid` [B, N] is false) as an
/// image [B, input_channels, height, width], node p at row p / width, column p % width: x, y, z,
/// or with options.input "filled-polar" the horizontal range and height with every empty pixel
/// filled (fill_empty_pixels). Normalised units throughout.
torch::Tensor nodes_as_image(const torch::Tensor& xyz, const torch::Tensor& valid, const NetOptions& options);

/// The releases' remove_zeros: range and height images [B, 1, H, W] whose empty pixels (`empty`
/// [B, 1, H, W]) each take the range and height of the farthest non-empty pixel in the 5 x 5
/// window around it, repeated until none is left (pixels filled in one pass fill others in the
/// next). A scan with no return stays zero. Returns [B, 2, H, W]: range, height.
torch::Tensor fill_empty_pixels(torch::Tensor range, torch::Tensor height, torch::Tensor empty);
/// A range-image network's output image y [B, 3 or 4, height, width] as node outputs
/// (split_node_outputs).
void split_image_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& options, NetOutput& out);

}  // namespace glidr::model
