#include "train/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/math.hpp"
#include "core/progress.hpp"
#include "data/chart.hpp"
#include "model/batchnorm.hpp"
#include "model/checkpoint.hpp"
#include "model/dslr.hpp"
#include "model/moves.hpp"
#include "model/threads.hpp"
#include "train/batches.hpp"
#include "train/clutter.hpp"

namespace glidr::train {
namespace {

using nlohmann::json;

void write_history(const std::filesystem::path& out, const std::vector<EpochRecord>& history) {
  write_text_atomically(out / "losses.csv", history_csv(history));
  std::vector<data::Series> series(4);
  series[0] = {"train total", {}, {31, 119, 180}};
  series[1] = {"val total", {}, {255, 127, 14}};
  series[2] = {"train l1", {}, {44, 160, 44}};
  series[3] = {"val l1", {}, {214, 39, 40}};
  for (const auto& r : history) {
    series[0].values.push_back(r.train.total);
    series[1].values.push_back(r.val.total);
    series[2].values.push_back(r.train.l1);
    series[3].values.push_back(r.val.l1);
  }
  data::write_png(out / "losses.png", data::line_chart("GLIDR TRAINING LOSS", "EPOCH", series, true));
}

std::string rng_text(const std::mt19937_64& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

double gradient_norm(const torch::Tensor& term, const std::vector<torch::Tensor>& parameters) {
  const auto grads = torch::autograd::grad({term}, parameters, {}, /*retain_graph=*/true, /*create_graph=*/false,
                                           /*allow_unused=*/true);
  double sum = 0;
  for (const auto& g : grads)
    if (g.defined()) sum += g.pow(2).sum().item<double>();
  return std::sqrt(sum);
}

/// The ranks hold the same weights and the same data order (the trainer's RNG); one line naming
/// the epoch otherwise. Cheap: two sums per parameter tensor and one gather of the RNG's text.
void check_ranks_agree(model::Generator& net, const std::string& rng_state, const model::Collective& group, int epoch) {
  torch::NoGradGuard no_grad;
  double sum = 0, absolute = 0;
  for (const auto& p : net.module()->parameters()) {
    sum += p.sum().item<double>();
    absolute += p.abs().sum().item<double>();
  }
  const auto [low, high] = group.min_max(torch::tensor({sum, absolute}, torch::kDouble), "weight check");
  const auto states = group.gather(rng_state, "data-order check");
  const bool same_order =
      std::all_of(states.begin(), states.end(), [&](const std::string& s) { return s == states[0]; });
  if (!torch::equal(low, high) || !same_order) {
    throw Error("rank " + std::to_string(group.rank()) + ": the ranks' " + (same_order ? "weights" : "data orders") +
                " differ after epoch " + std::to_string(epoch) + " (they must stay identical)");
  }
}

/// MOVES' Adam, the generator's and the discriminator's alike (MOVES.py: lr 1e-4, betas 0.5 / 0.999).
std::unique_ptr<torch::optim::Adam> moves_adam(const std::vector<torch::Tensor>& parameters) {
  return std::make_unique<torch::optim::Adam>(parameters, torch::optim::AdamOptions(1e-4).betas({0.5, 0.999}));
}

/// The (generator's) Adam of a run (stage 0) or of a DSLR stage. GLiDR, the CNN and TopoAE:
/// config.lr, weight decay but on BatchNorm's scale and shift. MOVES: moves_adam over E and G.
/// DSLR's stages: the released code's settings (stage 1, autoencoder.py: lr 1e-3, betas 0.9 /
/// 0.999, no decay; 2, discriminator.py: 6e-4, 0.1 / 0.999, 1e-5; 3, adversarial_training.py:
/// 1e-3, 0.1 / 0.999, 1e-5), over the stage's modules.
std::unique_ptr<torch::optim::Adam> make_optimizer(model::Generator& net, const TrainOptions& config, int stage) {
  if (net.moves()) return moves_adam(net.moves()->generator_parameters());
  if (stage == 0) {
    const auto groups = model::parameter_groups(net);
    std::vector<torch::optim::OptimizerParamGroup> adam_groups;
    adam_groups.emplace_back(groups.decayed,
                             std::make_unique<torch::optim::AdamOptions>(
                                 torch::optim::AdamOptions(config.lr).weight_decay(config.weight_decay)));
    adam_groups.emplace_back(groups.batchnorm, std::make_unique<torch::optim::AdamOptions>(
                                                   torch::optim::AdamOptions(config.lr).weight_decay(0)));
    return std::make_unique<torch::optim::Adam>(std::move(adam_groups), torch::optim::AdamOptions(config.lr));
  }
  struct Settings {
    double lr, beta1, weight_decay;
  };
  constexpr Settings kStages[3] = {{1e-3, 0.9, 0}, {6e-4, 0.1, 1e-5}, {1e-3, 0.1, 1e-5}};
  const Settings& s = kStages[stage - 1];
  net.dslr()->begin_stage(stage);
  return std::make_unique<torch::optim::Adam>(
      net.dslr()->stage_parameters(stage),
      torch::optim::AdamOptions(s.lr).betas({s.beta1, 0.999}).weight_decay(s.weight_decay));
}

/// The baselines' rules. DSLR's stages: three, each at least one epoch, summing to config.epochs
/// (a resumed run given more or fewer epochs lengthens or shortens its last stage); the other
/// networks have none. DSLR, MOVES and TopoAE train in one process (their losses pair the scans
/// of a batch) and have no GLiDR topology terms.
void check_network_rules(TrainOptions& config, int world, bool resume) {
  if (model::decodes_a_code(config.net)) {
    if (config.loss.topology != model::Topology::None)
      throw Error("train: --arch " + config.net.arch + " has no topology terms (--topo none)");
    if (world > 1)
      throw Error("train: --arch " + config.net.arch + " trains in one process (its loss pairs the scans of a batch)");
  }
  auto& stages = config.stage_epochs;
  if (config.net.arch != "dslr") {
    if (!stages.empty()) throw Error("train: stage epochs are for --arch dslr only");
    return;
  }
  if (stages.size() != 3) throw Error("train: --arch dslr needs the epochs of its three stages");
  if (std::accumulate(stages.begin(), stages.end(), 0) != config.epochs) {
    if (!resume) {
      throw Error("train: --stage-epochs " + std::to_string(stages[0]) + "," + std::to_string(stages[1]) + "," +
                  std::to_string(stages[2]) + " do not sum to --epochs " + std::to_string(config.epochs));
    }
    stages[2] = config.epochs - stages[0] - stages[1];
  }
  if (stages[2] < 1) {
    throw Error("train: --epochs " + std::to_string(config.epochs) +
                " leaves DSLR's stage 3 no epoch (stages 1 and 2 take " + std::to_string(stages[0] + stages[1]) + ")");
  }
}

}  // namespace

std::vector<int> dslr_default_stages(int epochs) {
  const int second = std::max(1, epochs / 6), first = std::max(1, (epochs - second) / 2);
  return {first, second, epochs - first - second};
}

double cosine_lr(double lr, double min_lr, int epoch, int epochs) {
  return min_lr + 0.5 * (lr - min_lr) * (1 + std::cos(kPi * epoch / std::max(1, epochs)));
}

void auto_lambdas(model::Generator& net, const torch::Tensor& input, const model::LossTarget& target,
                  model::LossOptions& loss, double fraction) {
  std::vector<torch::Tensor> saved;
  for (const auto& b : net.module()->buffers()) saved.push_back(b.clone());
  net.module()->train();
  const auto t = model::loss_tensors(net.forward(input, target.input_valid), target, loss);
  const auto parameters = net.module()->parameters();
  const double l1 = gradient_norm(t.l1, parameters);
  for (auto [term, lambda] : {std::pair{&t.topo_out, &loss.lambda_out},
                              {&t.topo_128, &loss.lambda_128},
                              {&t.topo_512, &loss.lambda_512},
                              {&t.topo_latent, &loss.lambda_latent}}) {
    if (!term->defined()) continue;
    const double g = gradient_norm(*term, parameters);
    *lambda = g > 0 && std::isfinite(g) ? fraction * l1 / g : 0.0;
  }
  torch::NoGradGuard no_grad;
  const auto buffers = net.module()->buffers();
  for (std::size_t i = 0; i < buffers.size(); ++i) buffers[i].copy_(saved[i]);
}

TrainResult train(TrainOptions config, bool resume, const std::shared_ptr<const model::Collective>& group_or_null) {
  // What this run's checkpoints must pass when read back (--resume, eval, augment), checked now
  // rather than after hours of training: the options go through config.json's own reader.
  (void)TrainOptions::from_json(config.to_json(), "the training options");
  const auto group = group_or_null ? group_or_null : std::make_shared<const model::Collective>();
  const bool lead = group->rank() == 0;  // writes the run folder
  const int world = group->world_size();
  const auto last_path = config.out / "last.pt", best_path = config.out / "best.pt";
  std::error_code ec;
  model::CheckpointMeta meta;
  if (resume) {
    if (lead) remove_stale_temporaries(config.out);  // a killed run's half-written checkpoint
    meta = model::read_checkpoint_meta(last_path);
    TrainOptions saved = TrainOptions::from_json(meta.config, last_path);
    saved.out = config.out;
    if (config.epochs > 0) saved.epochs = config.epochs;  // 0: the saved run's
    saved.threads = config.threads;
    config = saved;
  } else if (std::filesystem::exists(last_path, ec)) {
    fail(config.out, "already holds a run (last.pt); use --resume to continue it or choose another --out");
  }
  if (config.batch < 1 || config.epochs < 1) throw Error("train: --batch and --epochs must be positive");
  if (!config.init.empty() && config.net.arch != "glidr" && config.net.arch != "cnn")
    throw Error("train: --init is for --arch glidr and cnn (the others train in stages or pairs of networks)");
  if (config.batch % world != 0) {
    throw Error("train: --batch " + std::to_string(config.batch) +
                " is the global batch and must divide by the world size " + std::to_string(world));
  }
  config.world_size = world;
  check_network_rules(config, world, resume);
  std::optional<OutputFolder> run_folder;  // gone again if the data or the checkpoint fail
  if (lead) run_folder.emplace(config.out);
  const model::ComputeThreads threads(config.threads);

  PairTensors train_set =
      load_pairs(split_dir(config.data, "train"), config.net.height, config.net.width, config.max_train_frames);
  PairTensors val_set =
      load_pairs(split_dir(config.data, "val"), config.net.height, config.net.width, config.max_val_frames);
  if (config.loss.topology == model::Topology::Matched) {  // the targets' diagrams, once per pair
    // Not the training frames' when clutter changes their targets: the loss computes those per batch.
    if (config.static_clutter <= 0) compute_target_h0(train_set, config.net.scale);
    compute_target_h0(val_set, config.net.scale);
  }

  torch::manual_seed(config.seed);
  model::Generator net(config.net);
  int stage = config.stage_of(meta.epochs_done);  // DSLR's, else 0
  auto adam = make_optimizer(net, config, stage);
  model::Dslr dslr(net.dslr());                                                    // null but for --arch dslr
  model::Moves moves(net.moves());                                                 // null but for --arch moves
  auto critic = moves ? moves_adam(moves->discriminator->parameters()) : nullptr;  // MOVES' discriminator's own
  std::mt19937_64 rng(config.seed);
  TrainResult result;
  if (resume) {
    // A DSLR run resumed at a stage's first epoch starts that stage's optimiser afresh.
    const bool same_stage = meta.epochs_done == 0 || config.stage_of(meta.epochs_done - 1) == stage;
    meta = model::load_checkpoint(last_path, net, same_stage ? adam.get() : nullptr, critic.get());
    if (net.dslr()) net.dslr()->begin_stage(stage);  // E_d from the loaded E_s when stage 3 begins now
    std::istringstream(meta.rng_state) >> rng;
    for (const auto& r : meta.config.value("history", json::array()))
      result.history.push_back(EpochRecord::from_json(r));
  } else {
    if (!config.init.empty()) {  // its weights, a fresh optimiser; the config names it by its absolute path
      (void)model::load_checkpoint(config.init, net, nullptr);
      config.init = std::filesystem::absolute(config.init);
    }
    if (config.lambda_auto > 0) {
      // Every rank on the whole first batch, alone: the same weights everywhere, as one process's.
      const Batch first = make_batch(train_set, torch::arange(std::min<std::int64_t>(config.batch, train_set.frames())),
                                     config.net.scale);
      auto_lambdas(net, first.input, first.target, config.loss, config.lambda_auto);
      if (lead) {
        std::fprintf(stderr,
                     "train: --lambda-auto %g: lambda_out %.4g, lambda_128 %.4g, lambda_512 %.4g, lambda_latent %.4g\n",
                     config.lambda_auto, config.loss.lambda_out, config.loss.lambda_128, config.loss.lambda_512,
                     config.loss.lambda_latent);
      }
    }
  }
  if (group->distributed()) net.set_collective(group);
  const auto parameters = net.module()->parameters();
  meta.config = config.to_json();
  if (lead) {
    run_folder->keep();
    write_text_atomically(config.out / "config.json", meta.config.dump(2) + "\n");
  }
  const std::string rank_label =
      group->distributed() ? "rank " + std::to_string(group->rank()) + "/" + std::to_string(world) + " " : "";

  const std::int64_t batches = (train_set.frames() + config.batch - 1) / config.batch;
  ClutterOptions clutter;  // --static-clutter (train/clutter.hpp)
  clutter.per_frame = config.static_clutter;
  clutter.seed = config.seed;
  clutter.poles = config.clutter_poles;
  double allreduce_seconds = 0;
  std::int64_t steps = 0;
  for (int epoch = meta.epochs_done; epoch < config.epochs; ++epoch) {
    if (config.stage_of(epoch) != stage) {  // the next DSLR stage: its modules, a new optimiser
      stage = config.stage_of(epoch);
      adam = make_optimizer(net, config, stage);
    }
    // DSLR's stages and MOVES keep their optimisers' constant rates (the released code has no schedule).
    const double lr = stage || moves ? static_cast<torch::optim::AdamOptions&>(adam->param_groups()[0].options()).lr()
                                     : cosine_lr(config.lr, config.min_lr, epoch, config.epochs);
    for (auto& group_options : adam->param_groups())
      static_cast<torch::optim::AdamOptions&>(group_options.options()).lr(lr);
    std::vector<std::int64_t> order(static_cast<std::size_t>(train_set.frames()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);  // the same permutation on every rank
    const auto shuffled = torch::tensor(order, torch::kInt64);

    net.module()->train();
    LossSums sums;
    Progress progress(rank_label + "train epoch " + std::to_string(epoch + 1) + "/" + std::to_string(config.epochs),
                      std::size_t(batches), "batches");
    const auto start = std::chrono::steady_clock::now();
    for (std::int64_t b = 0; b < batches; ++b) {
      const auto index = shuffled.slice(0, b * config.batch, std::min(train_set.frames(), (b + 1) * config.batch));
      Batch batch = rank_batch(train_set, index, config.net.scale, *group);
      if (clutter.per_frame > 0) {
        add_static_clutter(batch.input, batch.target.xyz, batch.target.input_valid, batch.target.static_valid,
                           rank_frames(index, *group), epoch, config.net.scale, config.net.height, config.net.width,
                           clutter);
      }
      double discriminator = 0;
      if (critic) {  // MOVES: a discriminator step, then the generator's
        const auto d = model::moves_discriminator_loss(moves, batch.input, batch.target);
        critic->zero_grad();
        d.total.backward();
        critic->step();
        discriminator = d.adversarial;
      }
      auto terms = moves   ? model::moves_generator_loss(moves, batch.input, batch.target, config.loss)
                   : stage ? model::dslr_loss(dslr, batch.input, batch.target, stage, config.loss)
                           : batch_loss(net, batch, config.loss);
      terms.discriminator = discriminator;
      const LossMeans whole = sum_over_ranks(term_values(terms), *group);  // the global batch's
      if (!std::isfinite(whole.total)) {
        fail(config.out, "training diverged: non-finite loss at epoch " + std::to_string(epoch + 1) + " batch " +
                             std::to_string(b + 1) + "; the last good checkpoint is kept in last.pt");
      }
      adam->zero_grad();
      terms.total.backward();
      if (group->distributed()) {
        const auto reduce_start = std::chrono::steady_clock::now();
        group->sum_gradients(parameters);
        allreduce_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - reduce_start).count();
        ++steps;
      }
      adam->step();
      sums.add(whole);
      const LossMeans so_far = sums.means();
      char extra[200];
      if (moves)
        std::snprintf(
            extra, sizeof extra, "loss %.4g (l1 %.4g, return %.3g, adversarial %.3g, triplet %.3g; discriminator %.3g)",
            so_far.total, so_far.l1, so_far.return_bce, so_far.adversarial, so_far.contrastive, so_far.discriminator);
      else if (stage)
        std::snprintf(extra, sizeof extra, "stage %d loss %.4g (l1 %.4g, return %.3g, adversarial %.3g)", stage,
                      so_far.total, so_far.l1, so_far.return_bce, so_far.adversarial);
      else
        std::snprintf(extra, sizeof extra, "loss %.4g (l1 %.4g, topo %.3g/%.3g/%.3g/%.3g, return %.3g)", so_far.total,
                      so_far.l1, so_far.topo_out, so_far.topo_128, so_far.topo_512, so_far.topo_latent,
                      so_far.return_bce);
      progress.update(std::size_t(b + 1), extra);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    calibrate(net, train_set, config.bn_calibration, config, *group);
    const LossSums val = evaluate(net, val_set, config, *group);
    EpochRecord r;
    r.epoch = epoch + 1;
    r.lr = lr;
    r.seconds = seconds;
    r.scans_per_s = double(train_set.frames()) / seconds;
    r.train = sums.means();
    r.val = val.means();
    result.history.push_back(r);
    char summary[200];
    std::snprintf(summary, sizeof summary, "train %.4g  val %.4g (l1 %.4g)  %.3g scans/s", r.train.total, r.val.total,
                  r.val.l1, r.scans_per_s);
    progress.finish(summary);

    json history = json::array();
    for (const auto& h : result.history) history.push_back(h.to_json());
    meta.config["history"] = history;
    meta.epochs_done = epoch + 1;
    meta.rng_state = rng_text(rng);
    if (group->distributed()) check_ranks_agree(net, meta.rng_state, *group, epoch + 1);
    // The best checkpoint by reconstruction alone: the topology terms reward small embeddings.
    // DSLR's is one of its last stage's (before it, the model is a static autoencoder, not DSLR).
    const bool best = r.val.l1 < meta.best_val && stage == config.stage_of(config.epochs - 1);
    if (best) meta.best_val = r.val.l1;
    if (lead) {
      model::save_checkpoint(last_path, net, adam.get(), meta, critic.get());
      if (best) model::save_checkpoint(best_path, net, adam.get(), meta, critic.get());
      write_history(config.out, result.history);
    }
  }
  result.best_val_l1 = meta.best_val;
  for (const auto& r : result.history)
    if (r.val.l1 == meta.best_val) result.best_epoch = r.epoch;
  result.allreduce_ms = steps ? 1000.0 * allreduce_seconds / double(steps) : 0.0;
  group->barrier("end of training");  // no rank reports success before rank 0's checkpoint is written
  return result;
}

}  // namespace glidr::train
