#include "model/net_io.hpp"

#include <algorithm>

#include "core/math.hpp"

namespace glidr::model {

int output_channels(const NetOptions& o) { return o.return_head ? 4 : 3; }

void split_node_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& o, NetOutput& out) {
  if (o.coordinates == "polar") {
    const auto columns = torch::arange(y.size(1), y.options()).remainder(o.width);  // [N]
    const auto centre = kPi * (1 - 2 * (columns + 0.5) / o.width);
    const auto phi = centre + (kPi / o.width) * torch::tanh(y.select(2, 2));  // [B, N]
    const auto d = y.select(2, 0);
    out.xyz = torch::stack({d * torch::cos(phi), d * torch::sin(phi), y.select(2, 1)}, 2);
  } else {
    out.xyz = y.slice(2, 0, 3);
  }
  if (o.residual) out.xyz = out.xyz + xyz;
  if (o.return_head) out.return_logit = y.select(2, 3);
}

int input_channels(const NetOptions& o) { return o.input == "filled-polar" ? 2 : 3; }

torch::Tensor nodes_as_image(const torch::Tensor& xyz, const torch::Tensor& valid, const NetOptions& o) {
  const auto zeroed = xyz * valid.unsqueeze(-1).to(xyz.dtype());
  const auto image = zeroed.view({xyz.size(0), o.height, o.width, 3}).permute({0, 3, 1, 2}).contiguous();
  if (o.input != "filled-polar") return image;
  const auto range = torch::hypot(image.slice(1, 0, 1), image.slice(1, 1, 2));  // [B, 1, H, W]
  return fill_empty_pixels(range, image.slice(1, 2, 3), valid.logical_not().view({xyz.size(0), 1, o.height, o.width}));
}

torch::Tensor fill_empty_pixels(torch::Tensor range, torch::Tensor height, torch::Tensor empty) {
  range = range.masked_fill(empty, -1);  // loses every window's maximum to a return's range (>= 0)
  // Each pass reaches two pixels farther, so max(H, W) / 2 passes fill a scan with one return.
  const std::int64_t passes = (std::max(range.size(2), range.size(3)) + 1) / 2;
  for (std::int64_t pass = 0; pass < passes && empty.any().item<bool>(); ++pass) {
    const auto [pooled, index] = torch::max_pool2d_with_indices(range, {5, 5}, {1, 1}, {2, 2});
    const auto fill = empty & (pooled >= 0);
    const auto pooled_height = height.flatten(2).gather(2, index.flatten(2)).view_as(height);
    range = torch::where(fill, pooled, range);
    height = torch::where(fill, pooled_height, height);
    empty = empty & ~fill;
  }
  return torch::cat({range.clamp_min(0), height.masked_fill(empty, 0)}, 1);
}

void split_image_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& o, NetOutput& out) {
  split_node_outputs(y.permute({0, 2, 3, 1}).reshape({y.size(0), o.height * o.width, y.size(1)}), xyz, o, out);
}

}  // namespace glidr::model
