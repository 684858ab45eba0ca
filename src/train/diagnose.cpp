#include "train/diagnose.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "model/batchnorm.hpp"
#include "model/checkpoint.hpp"
#include "model/edgeconv.hpp"
#include "model/threads.hpp"
#include "train/batches.hpp"

namespace glidr::train {
namespace {

double effective_rank_of(const torch::Tensor& features) {
  const auto centred = (features - features.mean(0, true)).to(torch::kFloat64);
  const auto sigma = torch::linalg_svdvals(centred);
  const double total = sigma.sum().item<double>();
  if (!(total > 0)) return 0.0;
  const auto p = sigma / total;
  const auto kept = p.index({p.gt(0)});
  return std::exp(-(kept * kept.log()).sum().item<double>());
}

std::vector<BatchNormStats> batchnorm_stats(model::Generator& net) {
  std::vector<BatchNormStats> stats;
  for (const auto& item : net.module()->named_modules("", /*include_self=*/false)) {
    const auto& m = item.value();
    torch::Tensor scale, shift;
    if (auto* e = m->as<model::EdgeConvImpl>()) {
      scale = e->gamma;
      shift = e->beta;
    } else if (auto* b = m->as<model::BatchNormImpl>()) {
      scale = b->weight;
      shift = b->bias;
    } else {
      continue;
    }
    stats.push_back({item.key(), int(scale.numel()), scale.norm().item<double>(), shift.norm().item<double>()});
  }
  return stats;
}

OutputStats output_stats(model::Generator& net, const PairTensors& val_set, const PairTensors& train_set,
                         const TrainOptions& config) {
  torch::NoGradGuard no_grad;
  net.module()->eval();
  // The references' L1 as the loss counts it (a mean over the batches, as evaluate's): the identity
  // and the mean training scan, each node's mean static point over the training frames.
  model::LossOptions l1_only;
  l1_only.topology = model::Topology::None;
  l1_only.lambda_return = 0;
  const auto w = train_set.static_valid.to(torch::kFloat32).unsqueeze(-1);
  const auto mean_scan = ((train_set.static_xyz * w).sum(0) / w.sum(0).clamp_min(1)) / config.net.scale;  // [N, 3]
  auto l1_of = [&](const torch::Tensor& xyz, const model::LossTarget& target) {
    model::NetOutput out;
    out.xyz = xyz;
    return model::loss_tensors(out, target, l1_only).l1.item<double>();
  };
  OutputStats s;
  std::vector<torch::Tensor> xyz, logits;
  for (std::int64_t start = 0; start < val_set.frames(); start += config.batch) {
    const Batch b =
        make_batch(val_set, torch::arange(start, std::min(val_set.frames(), start + config.batch)), config.net.scale);
    const auto out = net.forward(b.input, b.target.input_valid);
    xyz.push_back(out.xyz);
    if (out.return_logit.defined()) logits.push_back(out.return_logit);
    s.identity_l1 += l1_of(b.input, b.target);
    s.mean_scan_l1 += l1_of(mean_scan.expand_as(b.target.xyz), b.target);
  }
  if (xyz.empty()) return s;
  s.identity_l1 /= double(xyz.size());
  s.mean_scan_l1 /= double(xyz.size());
  const auto both = val_set.both_valid.to(torch::kBool);
  s.output_spread = config.net.scale * node_spread(torch::cat(xyz), both);
  s.target_spread = node_spread(val_set.static_xyz, both);  // the pair files are in metres
  if (!logits.empty()) {
    const auto called = torch::cat(logits) >= 0, input = val_set.input_valid.to(torch::kBool);
    const auto no_return = input & ~both;
    s.false_returns = (called & no_return).sum().item<double>() / std::max(1.0, no_return.sum().item<double>());
    s.missed_returns = (~called & both).sum().item<double>() / std::max(1.0, both.sum().item<double>());
  }
  return s;
}

}  // namespace

double node_spread(const torch::Tensor& xyz, const torch::Tensor& valid) {
  const auto w = valid.to(torch::kDouble).unsqueeze(-1);  // [B, N, 1]
  const auto x = xyz.to(torch::kDouble);
  const auto count = w.sum(0).clamp_min(1);  // [N, 1]
  const auto mean = (x * w).sum(0) / count;
  const auto variance = ((x - mean) * w).pow(2).sum(0).sum(1) / count.squeeze(1);  // [N]
  const auto kept = valid.sum(0) >= 2;
  if (!kept.any().item<bool>()) return 0.0;
  return variance.index({kept}).sqrt().mean().item<double>();
}

double effective_rank(const std::vector<float>& features, std::int64_t rows, std::int64_t channels) {
  if (std::int64_t(features.size()) != rows * channels) throw Error("effective_rank: the matrix size does not match");
  return effective_rank_of(torch::from_blob(const_cast<float*>(features.data()), {rows, channels}, torch::kFloat32));
}

Diagnosis diagnose(const DiagnoseOptions& options) {
  const model::ComputeThreads threads(options.threads);
  const auto meta = model::read_checkpoint_meta(options.checkpoint);
  TrainOptions config = TrainOptions::from_json(meta.config, options.checkpoint);
  if (!options.data.empty()) config.data = options.data;
  model::Generator net = model::load_generator(options.checkpoint);
  const PairTensors val_set =
      load_pairs(split_dir(config.data, "val"), config.net.height, config.net.width, options.val_frames);
  // The topology terms play no part here: L1 (and the return head) only.
  config.loss.topology = model::Topology::None;

  Diagnosis d;
  d.batchnorm = batchnorm_stats(net);
  d.val_frames = val_set.frames();
  {  // Embeddings of the first validation frames, over their input nodes.
    torch::NoGradGuard no_grad;
    net.module()->eval();
    const auto index = torch::arange(std::min(options.rank_frames, val_set.frames()));
    const Batch b = make_batch(val_set, index, config.net.scale);
    const auto out = net.forward(b.input, b.target.input_valid);
    const auto keep = b.target.input_valid.to(torch::kBool);
    for (const auto& [name, tensor] : {std::pair{"embedding_64", out.embedding_64},
                                       {"embedding_128", out.embedding_128},
                                       {"embedding_512", out.embedding_512}}) {
      if (!tensor.defined()) continue;
      const auto nodes = tensor.index({keep});  // [M, C]
      const auto centred = nodes - nodes.mean(0, true);
      d.embeddings.push_back({name, int(nodes.size(1)), nodes.size(0), effective_rank_of(nodes),
                              std::sqrt((centred * centred).sum(1).mean().item<double>())});
    }
  }
  const LossSums saved = evaluate(net, val_set, config);
  d.val_l1 = saved.means().l1;
  const PairTensors train_set =
      load_pairs(split_dir(config.data, "train"), config.net.height, config.net.width, config.max_train_frames);
  d.outputs = output_stats(net, val_set, train_set, config);
  d.calibration_frames = std::min(options.calibration_frames, train_set.frames());  // calibrate() takes no more
  calibrate(net, train_set, options.calibration_frames, config);
  const LossSums calibrated = evaluate(net, val_set, config);
  d.val_l1_calibrated = calibrated.means().l1;
  return d;
}

nlohmann::json to_json(const Diagnosis& d) {
  nlohmann::json layers = nlohmann::json::array(), embeddings = nlohmann::json::array();
  for (const auto& b : d.batchnorm)
    layers.push_back(
        {{"layer", b.layer}, {"channels", b.channels}, {"scale_norm", b.scale_norm}, {"shift_norm", b.shift_norm}});
  for (const auto& e : d.embeddings)
    embeddings.push_back({{"name", e.name},
                          {"channels", e.channels},
                          {"nodes", e.nodes},
                          {"effective_rank", e.effective_rank},
                          {"rms_spread", e.rms_spread}});
  const auto& o = d.outputs;
  const nlohmann::json outputs = {{"output_spread", o.output_spread}, {"target_spread", o.target_spread},
                                  {"mean_scan_l1", o.mean_scan_l1},   {"identity_l1", o.identity_l1},
                                  {"false_returns", o.false_returns}, {"missed_returns", o.missed_returns}};
  return {{"batchnorm", layers},
          {"embeddings", embeddings},
          {"outputs", outputs},
          {"val_l1", d.val_l1},
          {"val_l1_calibrated", d.val_l1_calibrated},
          {"val_frames", d.val_frames},
          {"calibration_frames", d.calibration_frames}};
}

}  // namespace glidr::train
