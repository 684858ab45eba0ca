#include "model/network.hpp"

#include "core/error.hpp"
#include "model/batchnorm.hpp"
#include "model/dslr.hpp"
#include "model/edgeconv.hpp"
#include "model/glidr_net.hpp"
#include "model/moves.hpp"
#include "model/range_cnn.hpp"
#include "model/topoae.hpp"

namespace glidr::model {

LossTensors Network::loss_tensors(const torch::Tensor& input, const LossTarget& target, const LossOptions& loss) {
  return model::loss_tensors(forward(input, target.input_valid), target, loss);
}

void Network::begin_stage(int stage) {
  if (stage != 0) throw Error("--arch " + options_.arch + " trains in one stage, not stage " + std::to_string(stage));
}

StageOptimisers Network::optimisers(int /*stage*/, const AdamSettings& run) {
  const auto groups = parameter_groups(*module());
  std::vector<torch::optim::OptimizerParamGroup> adam_groups;
  adam_groups.emplace_back(groups.decayed, std::make_unique<torch::optim::AdamOptions>(
                                               torch::optim::AdamOptions(run.lr).weight_decay(run.weight_decay)));
  adam_groups.emplace_back(
      groups.batchnorm, std::make_unique<torch::optim::AdamOptions>(torch::optim::AdamOptions(run.lr).weight_decay(0)));
  StageOptimisers out;
  out.network = std::make_unique<torch::optim::Adam>(std::move(adam_groups), torch::optim::AdamOptions(run.lr));
  return out;
}

LossTerms Network::training_loss(const torch::Tensor& input, const LossTarget& target, const LossOptions& loss,
                                 int /*stage*/) {
  return weighted_terms(loss_tensors(input, target, loss), loss);
}

LossTerms Network::critic_loss(const torch::Tensor& /*input*/, const LossTarget& /*target*/) {
  throw Error("--arch " + options_.arch + " has no critic");
}

const std::vector<Architecture>& architectures() {
  static const std::vector<Architecture> all = {glidr_architecture(), range_cnn_architecture(), dslr_architecture(),
                                                moves_architecture(), topoae_architecture()};
  return all;
}

std::string architecture_names() {
  std::string names;
  for (const auto& a : architectures()) names += (names.empty() ? "" : ", ") + std::string(a.name);
  return names;
}

const Architecture& architecture(const std::string& name) {
  for (const auto& a : architectures())
    if (name == a.name) return a;
  throw Error("unknown architecture '" + name + "' (known: " + architecture_names() + ")");
}

Generator::Generator(const NetOptions& options) : network_(architecture(options.arch).make(options)) {}

void Generator::set_collective(std::shared_ptr<const Collective> collective) {
  if (!collective) collective = Collective::one_process();
  for (const auto& m : module()->modules(/*include_self=*/false)) {
    if (auto* e = m->as<EdgeConvImpl>()) e->collective = collective;
    if (auto* b = m->as<BatchNormImpl>()) b->collective = collective;
  }
}

}  // namespace glidr::model
