#pragma once
// One interface for every network the trainer, eval and augment run (GLiDR and the baselines of
// the paper's Table 1), each in its own file and registered here by name (NetOptions::arch):
//   glidr   model/glidr_net.hpp   the paper's graph generator
//   cnn     model/range_cnn.hpp   the "ConvNets" ablation: a range-image encoder-decoder
//   dslr    model/dslr.hpp        DSLR, in its release's three stages
//   moves   model/moves.hpp       MOVES, an adversarial pair of networks
//   topoae  model/topoae.hpp      the topological autoencoder
// A network gives its forward pass, its loss and its training: the stages it trains in and each
// stage's optimisers. The trainer runs any of them without knowing which.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "model/collective.hpp"
#include "model/loss.hpp"
#include "model/net_io.hpp"

namespace glidr::model {

/// The run's own Adam settings (a recipe's lr and weight decay), which a network may follow.
struct AdamSettings {
  double lr = 1e-3, weight_decay = 0;
};

/// A training stage's optimisers: the network's, and a critic's (MOVES' discriminator; null for
/// the others) that steps first on every batch. With `scheduled`, the run's cosine schedule sets
/// the network's rate; otherwise it keeps its own.
struct StageOptimisers {
  std::unique_ptr<torch::optim::Adam> network, critic;
  bool scheduled = true;
};

class Network {
 public:
  explicit Network(const NetOptions& options) : options_(options) {}
  virtual ~Network() = default;
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  /// xyz [B, N, 3] normalised, valid [B, N] bool (pixels with a return) -> the static scan.
  /// Outputs at invalid nodes are never read (losses, metrics and the augmented scan read valid
  /// nodes only).
  virtual NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid) = 0;
  /// The module that holds every parameter and buffer (what a checkpoint saves).
  virtual std::shared_ptr<torch::nn::Module> module() const = 0;
  const NetOptions& options() const { return options_; }

  /// The loss's terms, unweighted, on a batch's dynamic scans `input` [B, N, 3] through forward:
  /// the GLiDR loss's (model/loss.hpp). Validation and --lambda-auto read these.
  virtual LossTensors loss_tensors(const torch::Tensor& input, const LossTarget& target, const LossOptions& loss);
  /// Enters training stage `stage` (0 for a network of one stage; 1, 2, ... otherwise): which
  /// modules train. Entering the stage it is in again changes nothing but the modules' modes.
  virtual void begin_stage(int stage);
  /// The optimisers of `stage`: by default one Adam at the run's settings, with weight decay but on
  /// BatchNorm's scale and shift, on the run's schedule.
  virtual StageOptimisers optimisers(int stage, const AdamSettings& run);
  /// One training batch's loss in `stage`, for the network's optimiser: by default the weighted
  /// loss_tensors.
  virtual LossTerms training_loss(const torch::Tensor& input, const LossTarget& target, const LossOptions& loss,
                                  int stage);
  /// The critic's loss on the batch, for a network whose optimisers have a critic.
  virtual LossTerms critic_loss(const torch::Tensor& input, const LossTarget& target);
  /// The submodules (children of module()) that inference in the current stage does not run, a
  /// critic for one: an inference checkpoint leaves them out. None by default.
  virtual std::vector<std::string> training_only_modules() const { return {}; }

 protected:
  NetOptions options_;
};

/// A Network over a module holder (TORCH_MODULE) whose module's forward(xyz, valid) gives the
/// outputs: the defaults but for what a subclass overrides.
template <typename Holder>
class ModuleNetwork : public Network {
 public:
  explicit ModuleNetwork(const NetOptions& options) : Network(options), net_(options) {}
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid) override { return net_->forward(xyz, valid); }
  std::shared_ptr<torch::nn::Module> module() const override { return net_.ptr(); }

 protected:
  Holder net_;
};

/// An Architecture's `make` for a Network class built from the options alone.
template <typename N>
std::unique_ptr<Network> make_network(const NetOptions& options) {
  return std::make_unique<N>(options);
}

/// A registered architecture: its name, how to build it, and the training rules the trainer and
/// the command line check before a run.
struct Architecture {
  const char* name;
  /// Builds the network (throws Error for options it cannot take).
  std::unique_ptr<Network> (*make)(const NetOptions& options);
  /// Reconstructs a scan from a code of the whole scan: no offsets (--residual), no GLiDR topology
  /// terms, no --init, and one process (its losses pair the scans of a batch).
  bool decodes_a_code = false;
  /// Reads its scan as a range image (nodes_as_image): it can take NetOptions::input "filled-polar".
  bool reads_a_range_image = false;
  /// Keeps its release's Adam settings (the run's lr, weight decay and schedule do not apply).
  bool own_adam = false;
  /// Has a signature loss between its inputs and codes (LossOptions::lambda_latent).
  bool latent_term = false;
  /// Trains in this many stages (1: stage 0 throughout); `stage_epochs` splits a run's epochs.
  int stages = 1;
  std::vector<int> (*stage_epochs)(int epochs) = nullptr;
};

/// Every architecture, in the order of the list above.
const std::vector<Architecture>& architectures();
/// The architecture named `name`; throws Error naming the known ones otherwise.
const Architecture& architecture(const std::string& name);
/// "glidr, cnn, dslr, moves, topoae".
std::string architecture_names();

/// A shared handle to the network that options.arch names, as a TORCH_MODULE holder is to its
/// module: copies share one network.
class Generator {
 public:
  explicit Generator(const NetOptions& options);
  NetOutput forward(const torch::Tensor& xyz, const torch::Tensor& valid) { return network_->forward(xyz, valid); }
  std::shared_ptr<torch::nn::Module> module() const { return network_->module(); }
  const NetOptions& options() const { return network_->options(); }
  Network& network() const { return *network_; }
  /// The ranks over which every BatchNorm (EdgeConv's included) takes its training statistics
  /// (null: this process's batch alone).
  void set_collective(std::shared_ptr<const Collective> collective);

 private:
  std::shared_ptr<Network> network_;
};

}  // namespace glidr::model
