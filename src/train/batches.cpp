#include "train/batches.hpp"

#include <algorithm>

#include "model/batchnorm.hpp"

namespace glidr::train {

Batch make_batch(const PairTensors& data, const torch::Tensor& index, float scale) {
  Batch b{data.dynamic_xyz.index_select(0, index) / scale,
          {data.static_xyz.index_select(0, index) / scale, data.both_valid.index_select(0, index),
           data.input_valid.index_select(0, index), {}}};
  if (!data.target_h0.empty()) {
    const auto* i = index.data_ptr<std::int64_t>();
    for (std::int64_t k = 0; k < index.size(0); ++k) b.target.h0.push_back(&data.target_h0[std::size_t(i[k])]);
  }
  return b;
}

model::LossTerms batch_loss(model::Generator& net, const Batch& b, const model::LossOptions& loss) {
  return model::glidr_loss(net.forward(b.input, b.target.input_valid), b.target, loss);
}

void LossSums::add(const model::LossTerms& t) {
  total += t.total.item<double>();
  l1 += t.l1;
  topo_out += t.topo_out;
  topo_128 += t.topo_128;
  topo_512 += t.topo_512;
  return_bce += t.return_bce;
  ++batches;
}

LossMeans LossSums::means() const {
  return {mean(total), mean(l1), mean(topo_out), mean(topo_128), mean(topo_512), mean(return_bce)};
}

void calibrate(model::Generator& net, const PairTensors& train_set, std::int64_t frames, const TrainOptions& config) {
  frames = std::min(frames, train_set.frames());
  if (frames <= 0) return;
  // Frames spread evenly over the set (consecutive frames of one sequence would all share a town).
  const auto spread = (torch::arange(frames, torch::kInt64) * train_set.frames()).div(frames, "floor");
  const int batches = int((frames + config.batch - 1) / config.batch);
  model::recalibrate_batchnorm(net, batches, [&](int t) {
    const auto index = spread.slice(0, std::int64_t(t) * config.batch, std::min(frames, std::int64_t(t + 1) * config.batch));
    const Batch b = make_batch(train_set, index, config.net.scale);
    net.forward(b.input, b.target.input_valid);
  });
}

LossSums evaluate(model::Generator& net, const PairTensors& data, const TrainOptions& config) {
  torch::NoGradGuard no_grad;
  net.module()->eval();
  LossSums sums;
  for (std::int64_t start = 0; start < data.frames(); start += config.batch) {
    const auto index = torch::arange(start, std::min(data.frames(), start + config.batch));
    sums.add(batch_loss(net, make_batch(data, index, config.net.scale), config.loss));
  }
  return sums;
}

}  // namespace glidr::train
