#include "train/batches.hpp"

#include <algorithm>

#include "model/batchnorm.hpp"

namespace glidr::train {

Batch make_batch(const PairTensors& data, const torch::Tensor& index, float scale) {
  Batch b{data.dynamic_xyz.index_select(0, index) / scale,
          {data.static_xyz.index_select(0, index) / scale,
           data.both_valid.index_select(0, index),
           data.input_valid.index_select(0, index),
           {},
           {},
           data.static_valid.index_select(0, index)}};
  if (!data.target_h0.empty()) {
    const auto* i = index.data_ptr<std::int64_t>();
    for (std::int64_t k = 0; k < index.size(0); ++k) b.target.h0.push_back(&data.target_h0[std::size_t(i[k])]);
  }
  return b;
}

torch::Tensor rank_frames(const torch::Tensor& index, const model::Collective& group) {
  if (!group.distributed()) return index;
  return index.slice(0, group.rank(), index.size(0), group.world_size()).contiguous();
}

Batch rank_batch(const PairTensors& data, const torch::Tensor& index, float scale, const model::Collective& group) {
  if (!group.distributed()) return make_batch(data, index, scale);
  Batch b = make_batch(data, rank_frames(index, group), scale);
  b.target.totals.scans = double(index.size(0));
  b.target.totals.both_valid = data.both_valid.index_select(0, index).sum().item<double>();
  b.target.totals.input_valid = data.input_valid.index_select(0, index).sum().item<double>();
  return b;
}

model::LossTerms batch_loss(model::Generator& net, const Batch& b, const model::LossOptions& loss) {
  return model::weighted_terms(net.network().loss_tensors(b.input, b.target, loss), loss);
}

void LossSums::add(const model::LossTerms& t) { add(term_values(t)); }

void LossSums::add(const LossMeans& m) {
  for (const auto& [name, term] : LossMeans::terms()) sum.*term += m.*term;
  ++batches;
}

LossMeans term_values(const model::LossTerms& t) {
  return {t.total.item<double>(), t.l1,          t.topo_out,    t.topo_128,    t.topo_512,
          t.return_bce,           t.adversarial, t.topo_latent, t.contrastive, t.discriminator};
}

LossMeans sum_over_ranks(const LossMeans& m, const model::Collective& group) {
  if (!group.distributed()) return m;
  std::vector<double> values;
  for (const auto& [name, term] : LossMeans::terms()) values.push_back(m.*term);
  auto v = torch::tensor(values, torch::kDouble);
  group.sum_in_place(v, "loss all-reduce");
  LossMeans out;
  const auto* s = v.data_ptr<double>();
  for (const auto& [name, term] : LossMeans::terms()) out.*term = *s++;
  return out;
}

LossMeans LossSums::means() const {
  const double n = batches ? double(batches) : 1.0;
  LossMeans out;
  for (const auto& [name, term] : LossMeans::terms()) out.*term = sum.*term / n;
  return out;
}

void calibrate(model::Generator& net, const PairTensors& train_set, std::int64_t frames, const TrainOptions& config,
               const model::Collective& group) {
  frames = std::min(frames, train_set.frames());
  if (frames <= 0) return;
  // Frames spread evenly over the set (consecutive frames of one sequence would all share a town).
  const auto spread = (torch::arange(frames, torch::kInt64) * train_set.frames()).div(frames, "floor");
  const int batches = int((frames + config.batch - 1) / config.batch);
  model::recalibrate_batchnorm(*net.module(), batches, [&](int t) {
    const auto index =
        spread.slice(0, std::int64_t(t) * config.batch, std::min(frames, std::int64_t(t + 1) * config.batch));
    const Batch b = rank_batch(train_set, index, config.net.scale, group);
    net.forward(b.input, b.target.input_valid);
  });
}

LossSums evaluate(model::Generator& net, const PairTensors& data, const TrainOptions& config,
                  const model::Collective& group) {
  torch::NoGradGuard no_grad;
  net.module()->eval();
  LossSums sums;
  for (std::int64_t start = 0; start < data.frames(); start += config.batch) {
    const auto index = torch::arange(start, std::min(data.frames(), start + config.batch));
    sums.add(batch_loss(net, rank_batch(data, index, config.net.scale, group), config.loss));
  }
  // Each batch's value is the sum of the ranks' parts, so the sums over batches are too.
  sums.sum = sum_over_ranks(sums.sum, group);
  return sums;
}

}  // namespace glidr::train
