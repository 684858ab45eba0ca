#include "model/net_io.hpp"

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

torch::Tensor nodes_as_image(const torch::Tensor& xyz, const torch::Tensor& valid, const NetOptions& o) {
  const auto zeroed = xyz * valid.unsqueeze(-1).to(xyz.dtype());
  return zeroed.view({xyz.size(0), o.height, o.width, 3}).permute({0, 3, 1, 2}).contiguous();
}

void split_image_outputs(const torch::Tensor& y, const torch::Tensor& xyz, const NetOptions& o, NetOutput& out) {
  split_node_outputs(y.permute({0, 2, 3, 1}).reshape({y.size(0), o.height * o.width, y.size(1)}), xyz, o, out);
}

}  // namespace glidr::model
