#include "model/loss.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "core/error.hpp"
#include "topo/levelset_h0.hpp"

namespace glidr::model {
namespace {

/// Each scan's H0 of points [B, N, D] over its valid nodes [B, N], in parallel (no gradient).
std::vector<topo::H0Result> batch_h0(const torch::Tensor& points, const torch::Tensor& valid) {
  const std::int64_t B = points.size(0), N = points.size(1), D = points.size(2);
  const auto host = points.detach().to(torch::kFloat32).contiguous();
  const auto mask = valid.to(torch::kBool).contiguous();
  std::vector<topo::H0Result> h0(static_cast<std::size_t>(B));
  tbb::parallel_for(std::int64_t(0), B, [&](std::int64_t b) {
    const bool* m = mask[b].data_ptr<bool>();
    const std::vector<bool> keep(m, m + N);
    h0[std::size_t(b)] = topo::persistence_h0(host[b].data_ptr<float>(), int(N), int(D), &keep);
  });
  return h0;
}

/// Lengths [E] of `edges` in points [N, D], differentiable; clamped so that coincident points
/// give a zero, not a NaN, gradient.
torch::Tensor edge_lengths(const torch::Tensor& points, const std::vector<topo::MstEdge>& edges) {
  auto ends = torch::empty({std::int64_t(edges.size()), 2}, torch::kInt64);
  auto* e = ends.data_ptr<std::int64_t>();
  for (std::size_t k = 0; k < edges.size(); ++k) {
    e[2 * k] = edges[k].a;
    e[2 * k + 1] = edges[k].b;
  }
  const auto diff = points.index_select(0, ends.select(1, 0)) - points.index_select(0, ends.select(1, 1));
  return (diff * diff).sum(1).clamp_min(1e-12).sqrt();
}

/// The RMS distance between the points [N, D] at `nodes`: sqrt(2 mean |p - mean|^2).
torch::Tensor rms_pairwise_distance(const torch::Tensor& points, const torch::Tensor& nodes) {
  const auto kept = points.index_select(0, nodes);
  const auto centred = kept - kept.mean(0, true);
  return (2.0 * (centred * centred).sum(1).mean()).clamp_min(1e-24).sqrt();
}

/// The target H0 of each scan: the given ones, or computed here.
std::vector<const topo::H0Result*> target_diagrams(const std::vector<const topo::H0Result*>& given,
                                                   const torch::Tensor& target, const torch::Tensor& valid,
                                                   std::vector<topo::H0Result>& storage) {
  if (!given.empty()) {
    if (std::int64_t(given.size()) != target.size(0)) throw Error("loss: target diagrams for a different batch size");
    return given;
  }
  storage = batch_h0(target, valid);
  std::vector<const topo::H0Result*> out;
  for (const auto& h : storage) out.push_back(&h);
  return out;
}

torch::Tensor zero_like_sum(const torch::Tensor& x) { return x.sum() * 0.0; }

}  // namespace

LossNorm parse_loss_norm(const std::string& name) {
  if (name == "scan") return LossNorm::Scan;
  if (name == "element") return LossNorm::Element;
  throw Error("unknown loss normalisation '" + name + "' (known: scan, element)");
}

std::string loss_norm_name(LossNorm norm) { return norm == LossNorm::Scan ? "scan" : "element"; }

Topology parse_topology(const std::string& name) {
  if (name == "none") return Topology::None;
  if (name == "paper") return Topology::Paper;
  if (name == "authors-code") return Topology::AuthorsCode;
  if (name == "matched") return Topology::Matched;
  throw Error("unknown topology loss '" + name + "' (known: none, paper, authors-code, matched)");
}

std::string topology_name(Topology topology) {
  switch (topology) {
    case Topology::None:
      return "none";
    case Topology::Paper:
      return "paper";
    case Topology::AuthorsCode:
      return "authors-code";
    case Topology::Matched:
      return "matched";
  }
  return "none";
}

topo::H0Result target_h0(const torch::Tensor& xyz, const torch::Tensor& valid) {
  return std::move(batch_h0(xyz.unsqueeze(0), valid.unsqueeze(0))[0]);
}

torch::Tensor topology_loss(const torch::Tensor& points, const torch::Tensor& valid, LossNorm norm) {
  const auto h0 = batch_h0(points, valid);
  std::vector<torch::Tensor> per_scan;
  for (std::int64_t b = 0; b < points.size(0); ++b) {
    const auto& edges = h0[std::size_t(b)].edges;
    if (edges.empty()) {
      per_scan.push_back(zero_like_sum(points));
      continue;
    }
    const auto lengths = edge_lengths(points[b], edges);
    per_scan.push_back(norm == LossNorm::Scan ? lengths.sum() : lengths.mean());
  }
  return per_scan.empty() ? zero_like_sum(points) : torch::stack(per_scan).mean();
}

namespace {

/// The mean over the batch of `cost(b, mst, target_mst)` per scan: `points`' MSTs [B, N, D] over
/// `valid` computed here, the target's given; a scan with no edge in either costs 0.
template <class Cost>
torch::Tensor mean_matched_cost(const torch::Tensor& points, const torch::Tensor& valid,
                                const std::vector<const topo::H0Result*>& target, Cost cost) {
  if (std::int64_t(target.size()) != points.size(0)) throw Error("loss: target diagrams for a different batch size");
  const auto h0 = batch_h0(points, valid);
  std::vector<torch::Tensor> per_scan;
  for (std::int64_t b = 0; b < points.size(0); ++b) {
    const auto& edges = h0[std::size_t(b)].edges;
    const auto& target_edges = target[std::size_t(b)]->edges;
    per_scan.push_back(edges.empty() || target_edges.empty() ? zero_like_sum(points) : cost(b, edges, target_edges));
  }
  return per_scan.empty() ? zero_like_sum(points) : torch::stack(per_scan).mean();
}

}  // namespace

torch::Tensor diagram_loss(const torch::Tensor& points, const torch::Tensor& target_xyz, const torch::Tensor& valid,
                           const std::vector<const topo::H0Result*>& target, LossNorm norm) {
  const auto x = target_xyz.detach().to(points.dtype());
  return mean_matched_cost(points, valid, target, [&](std::int64_t b, const auto& edges, const auto& target_edges) {
    if (edges.size() != target_edges.size()) {
      throw Error("loss: the output has " + std::to_string(edges.size() + 1) + " nodes and its target " +
                  std::to_string(target_edges.size() + 1));
    }
    // Both sets' deaths, sorted, as the same function of their points: equal sets cost exactly 0.
    const auto deaths = std::get<0>(edge_lengths(x[b], target_edges).sort());
    const auto sorted = std::get<0>(edge_lengths(points[b], edges).sort());
    const auto cost = (sorted - deaths).abs();
    return norm == LossNorm::Scan ? cost.sum() : cost.mean();
  });
}

torch::Tensor signature_loss(const torch::Tensor& embedding, const torch::Tensor& target_xyz,
                             const torch::Tensor& valid, const std::vector<const topo::H0Result*>& target,
                             LossNorm norm) {
  const auto x = target_xyz.detach().to(embedding.dtype());
  return mean_matched_cost(embedding, valid, target, [&](std::int64_t b, const auto& z_edges, const auto& x_edges) {
    const auto nodes = valid[b].to(torch::kBool).nonzero().squeeze(1);
    const auto z_scale = rms_pairwise_distance(embedding[b], nodes), x_scale = rms_pairwise_distance(x[b], nodes);
    // 1/2 |A_X[pi_X] - A_Z[pi_X]|^2 + 1/2 |A_Z[pi_Z] - A_X[pi_Z]|^2, each A normalised by its scale.
    const auto on_x = edge_lengths(x[b], x_edges) / x_scale - edge_lengths(embedding[b], x_edges) / z_scale;
    const auto on_z = edge_lengths(embedding[b], z_edges) / z_scale - edge_lengths(x[b], z_edges) / x_scale;
    const auto cost = 0.5 * ((on_x * on_x).sum() + (on_z * on_z).sum());
    return norm == LossNorm::Scan ? cost : cost / double(x_edges.size() + z_edges.size());
  });
}

torch::Tensor latent_signature_loss(const torch::Tensor& code, const torch::Tensor& input) {
  const auto all = torch::ones({1, code.size(0)}, torch::kBool);
  const auto x = input.detach().unsqueeze(0);
  const auto h0 = target_h0(x[0], all[0]);
  return signature_loss(code.unsqueeze(0), x, all, {&h0}, LossNorm::Scan);
}

torch::Tensor authors_code_loss(const torch::Tensor& values) {
  if (values.dim() != 2 || values.size(1) != 16) throw Error("loss: the authors' topology term takes 16 values a scan");
  const auto host = values.detach().to(torch::kFloat32).contiguous();
  std::vector<torch::Tensor> per_scan;
  for (std::int64_t b = 0; b < values.size(0); ++b) {
    const auto pairs = topo::superlevel_h0(host[b].data_ptr<float>(), 16, topo::authors_grid_edges());
    std::vector<std::int64_t> births, deaths;
    std::vector<std::uint8_t> essential;
    for (const auto& p : pairs) {
      births.push_back(p.birth);
      deaths.push_back(std::max(p.death, 0));
      essential.push_back(p.death < 0);
    }
    const auto v = values[b];
    const auto born = v.index_select(0, torch::tensor(births, torch::kInt64));
    const auto died = v.index_select(0, torch::tensor(deaths, torch::kInt64));
    const auto is_essential = torch::tensor(essential, torch::kUInt8).to(torch::kBool);
    // |death - birth|, the essential class's death taken as -1 (the released cost's min_value).
    const auto lifetimes = torch::where(is_essential, (-1.0 - born).abs(), (died - born).abs());
    const auto sorted = std::get<0>(lifetimes.sort(0, /*descending=*/true));
    per_scan.push_back(sorted.size(0) > 1 ? sorted.slice(0, 1).sum() : zero_like_sum(v));
  }
  return per_scan.empty() ? zero_like_sum(values) : torch::stack(per_scan).mean();
}

torch::Tensor authors_code_edge_values(const torch::Tensor& features, const torch::Tensor& valid) {
  const auto host = features.detach().to(torch::kFloat32).contiguous();
  const auto mask = valid.to(torch::kBool).contiguous();
  std::vector<torch::Tensor> per_scan;
  for (std::int64_t b = 0; b < features.size(0); ++b) {
    const auto nodes = mask[b].nonzero().squeeze(1);
    if (nodes.size(0) < 16) {
      per_scan.push_back(features[b].select(1, 0).slice(0, 0, 16) * 0.0);
      continue;
    }
    const std::int64_t first = nodes[0].item<std::int64_t>(), C = features.size(2);
    const float* f = host[b].data_ptr<float>();
    std::vector<std::pair<double, std::int64_t>> nearest;
    const auto* n = nodes.data_ptr<std::int64_t>();
    for (std::int64_t k = 0; k < nodes.size(0); ++k) {
      double d = 0;
      for (std::int64_t c = 0; c < C; ++c) {
        const double diff = double(f[n[k] * C + c]) - double(f[first * C + c]);
        d += diff * diff;
      }
      nearest.push_back({d, n[k]});
    }
    std::partial_sort(nearest.begin(), nearest.begin() + 16, nearest.end());  // nearest first, ties by index
    std::vector<std::int64_t> index;
    for (int k = 0; k < 16; ++k) index.push_back(nearest[std::size_t(k)].second);
    const auto channel = features[b].select(1, 0);
    per_scan.push_back(channel.index_select(0, torch::tensor(index, torch::kInt64)) - channel[first]);
  }
  return per_scan.empty() ? features.select(2, 0).slice(1, 0, 16) * 0.0 : torch::stack(per_scan);
}

torch::Tensor authors_code_output_values(const torch::Tensor& xyz, const torch::Tensor& valid) {
  const auto mask = valid.to(torch::kBool);
  std::vector<torch::Tensor> per_scan;
  for (std::int64_t b = 0; b < xyz.size(0); ++b) {
    const auto nodes = mask[b].nonzero().squeeze(1).slice(0, 0, 16);
    auto values = xyz[b].select(1, 0).index_select(0, nodes);
    if (values.size(0) < 16) values = torch::cat({values, torch::zeros({16 - values.size(0)}, values.options())});
    per_scan.push_back(values);
  }
  return per_scan.empty() ? xyz.select(2, 0).slice(1, 0, 16) * 0.0 : torch::stack(per_scan);
}

LossTensors loss_tensors(const NetOutput& output, const LossTarget& target, const LossOptions& options) {
  LossTensors t;
  const auto both = target.both_valid.to(torch::kBool);
  const auto mask = both.to(output.xyz.dtype()).unsqueeze(-1);  // [B, N, 1]
  const auto absolute = ((output.xyz - target.xyz).abs() * mask).sum();
  const auto& totals = target.totals;
  const double local_scans = double(output.xyz.size(0)), batch = totals.scans > 0 ? totals.scans : local_scans;
  if (options.norm == LossNorm::Scan)
    t.l1 = absolute / batch;
  else
    t.l1 = totals.scans > 0 ? absolute / std::max(1.0, 3.0 * totals.both_valid)
                            : absolute / (3.0 * mask.sum()).clamp_min(1.0);
  if (output.return_logit.defined() && options.lambda_return > 0) {
    const auto weight = target.input_valid.to(output.return_logit.dtype());
    const auto bce = torch::binary_cross_entropy_with_logits(output.return_logit, both.to(weight.dtype()), weight, {},
                                                             at::Reduction::Sum);
    if (options.norm == LossNorm::Scan)
      t.return_bce = bce / batch;
    else
      t.return_bce = totals.scans > 0 ? bce / std::max(1.0, totals.input_valid) : bce / weight.sum().clamp_min(1.0);
  }
  const bool use_out = options.lambda_out > 0, use_128 = options.lambda_128 > 0, use_512 = options.lambda_512 > 0;
  switch (options.topology) {
    case Topology::None:
      break;
    case Topology::Paper:
      if (use_out) t.topo_out = topology_loss(output.xyz, both, options.norm);
      if (use_128 && output.embedding_128.defined())
        t.topo_128 = topology_loss(output.embedding_128, both, options.norm);
      if (use_512 && output.embedding_512.defined())
        t.topo_512 = topology_loss(output.embedding_512, both, options.norm);
      break;
    case Topology::AuthorsCode:
      // The released code's "hidden" tensors: the edge features of the 2nd and 3rd EdgeConv inputs.
      if (use_out) t.topo_out = authors_code_loss(authors_code_output_values(output.xyz, both));
      if (use_128 && output.embedding_64.defined())
        t.topo_128 = authors_code_loss(authors_code_edge_values(output.embedding_64, target.input_valid));
      if (use_512 && output.embedding_128.defined())
        t.topo_512 = authors_code_loss(authors_code_edge_values(output.embedding_128, target.input_valid));
      break;
    case Topology::Matched: {
      std::vector<topo::H0Result> storage;
      const auto diagrams = target_diagrams(target.h0, target.xyz, both, storage);
      if (use_out) t.topo_out = diagram_loss(output.xyz, target.xyz, both, diagrams, options.norm);
      if (use_128 && output.embedding_128.defined())
        t.topo_128 = signature_loss(output.embedding_128, target.xyz, both, diagrams, options.norm);
      if (use_512 && output.embedding_512.defined())
        t.topo_512 = signature_loss(output.embedding_512, target.xyz, both, diagrams, options.norm);
      break;
    }
  }
  if (batch != local_scans) {  // the topology terms are means over the scans: this part's share of the whole's
    for (auto* term : {&t.topo_out, &t.topo_128, &t.topo_512})
      if (term->defined()) *term = *term * (local_scans / batch);
  }
  return t;
}

LossTerms glidr_loss(const NetOutput& output, const LossTarget& target, const LossOptions& options) {
  return weighted_terms(loss_tensors(output, target, options), options);
}

LossTerms weighted_terms(const LossTensors& t, const LossOptions& options) {
  LossTerms terms;
  terms.total = t.l1;
  terms.l1 = t.l1.item<double>();
  auto add = [&](const torch::Tensor& x, double lambda, double& record) {
    if (!x.defined()) return;
    record = x.item<double>();
    terms.total = terms.total + lambda * x;
  };
  add(t.topo_out, options.lambda_out, terms.topo_out);
  add(t.topo_128, options.lambda_128, terms.topo_128);
  add(t.topo_512, options.lambda_512, terms.topo_512);
  add(t.return_bce, options.lambda_return, terms.return_bce);
  add(t.topo_latent, options.lambda_latent, terms.topo_latent);
  return terms;
}

}  // namespace glidr::model
