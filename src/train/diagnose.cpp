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

}  // namespace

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
  return {{"batchnorm", layers},        {"embeddings", embeddings},
          {"val_l1", d.val_l1},         {"val_l1_calibrated", d.val_l1_calibrated},
          {"val_frames", d.val_frames}, {"calibration_frames", d.calibration_frames}};
}

}  // namespace glidr::train
