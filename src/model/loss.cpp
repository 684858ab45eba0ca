#include "model/loss.hpp"

#include <tbb/parallel_for.h>

#include "data/error.hpp"
#include "topo/persistence_h0.hpp"

namespace glidr::model {

LossNorm parse_loss_norm(const std::string& name) {
  if (name == "scan") return LossNorm::Scan;
  if (name == "element") return LossNorm::Element;
  throw Error("unknown loss normalisation '" + name + "' (known: scan, element)");
}

torch::Tensor topology_loss(const torch::Tensor& points, const torch::Tensor& valid, LossNorm norm) {
  const std::int64_t B = points.size(0), N = points.size(1), D = points.size(2);
  const auto host = points.detach().to(torch::kFloat32).contiguous();
  const auto mask = valid.to(torch::kBool).contiguous();
  // The MSTs of the scans, in parallel (no gradient flows through the choice of edges).
  std::vector<topo::H0Result> h0(static_cast<std::size_t>(B));
  tbb::parallel_for(std::int64_t(0), B, [&](std::int64_t b) {
    std::vector<bool> keep(static_cast<std::size_t>(N));
    const bool* m = mask[b].data_ptr<bool>();
    for (std::int64_t i = 0; i < N; ++i) keep[std::size_t(i)] = m[i];
    h0[std::size_t(b)] = topo::persistence_h0(host[b].data_ptr<float>(), int(N), int(D), &keep);
  });
  std::vector<torch::Tensor> per_scan;
  for (std::int64_t b = 0; b < B; ++b) {
    const auto& edges = h0[std::size_t(b)].edges;
    if (edges.empty()) {
      per_scan.push_back(points.sum() * 0.0);
      continue;
    }
    auto ends = torch::empty({std::int64_t(edges.size()), 2}, torch::kInt64);
    auto* e = ends.data_ptr<std::int64_t>();
    for (std::size_t k = 0; k < edges.size(); ++k) {
      e[2 * k] = edges[k].a;
      e[2 * k + 1] = edges[k].b;
    }
    const auto diff = points[b].index_select(0, ends.select(1, 0)) - points[b].index_select(0, ends.select(1, 1));
    // The MST edge lengths; clamped so that coincident points give a zero, not a NaN, gradient.
    const auto lengths = (diff * diff).sum(1).clamp_min(1e-12).sqrt();
    per_scan.push_back(norm == LossNorm::Scan ? lengths.sum() : lengths.mean());
  }
  return torch::stack(per_scan).mean();
}

LossTerms glidr_loss(const NetOutput& output, const torch::Tensor& target, const torch::Tensor& valid,
                     const LossOptions& options) {
  const auto mask = valid.to(output.xyz.dtype()).unsqueeze(-1);  // [B, N, 1]
  const auto absolute = ((output.xyz - target).abs() * mask).sum();
  const double batch = double(output.xyz.size(0));
  const auto l1 = options.norm == LossNorm::Scan ? absolute / batch : absolute / (3.0 * mask.sum()).clamp_min(1.0);
  LossTerms terms;
  terms.total = l1;
  terms.l1 = l1.item<double>();
  if (!options.topology) return terms;
  auto add = [&](const torch::Tensor& x, double lambda, double& record) {
    if (!x.defined() || lambda == 0) return;
    const auto t = topology_loss(x, valid, options.norm);
    record = t.item<double>();
    terms.total = terms.total + lambda * t;
  };
  add(output.xyz, options.lambda_out, terms.topo_out);
  add(output.embedding_128, options.lambda_128, terms.topo_128);
  add(output.embedding_512, options.lambda_512, terms.topo_512);
  return terms;
}

}  // namespace glidr::model
