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
#include "model/network.hpp"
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

/// "glidr and cnn": the architectures for which `keep` holds.
template <typename Keep>
std::string names_where(Keep keep) {
  std::vector<std::string> names;
  for (const auto& a : model::architectures())
    if (keep(a)) names.emplace_back(a.name);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return out;
}

/// The architecture's rules for a run: one that decodes a code takes no --init, no topology terms
/// and no second rank; one in stages gives each stage at least one epoch, summing to
/// config.epochs (a resumed run given more or fewer epochs lengthens or shortens its last stage).
void check_architecture_rules(TrainOptions& config, int world, bool resume) {
  const model::Architecture& arch = model::architecture(config.net.arch);
  const std::string flag = "--arch " + config.net.arch;
  if (config.net.input != "xyz" && !arch.reads_a_range_image)
    throw Error("train: --input-image " + config.net.input + " is for --arch " +
                names_where([](const model::Architecture& a) { return a.reads_a_range_image; }) + ", not " + flag);
  if (arch.decodes_a_code) {
    if (!config.init.empty())
      throw Error("train: --init is for --arch " +
                  names_where([](const model::Architecture& a) { return !a.decodes_a_code; }) +
                  " (the others train in stages or pairs of networks)");
    if (config.loss.topology != model::Topology::None)
      throw Error("train: " + flag + " has no topology terms (--topo none)");
    if (world > 1) throw Error("train: " + flag + " trains in one process (its loss pairs the scans of a batch)");
  }
  auto& stages = config.stage_epochs;
  if (arch.stages == 1) {
    if (!stages.empty())
      throw Error("train: stage epochs are for --arch " +
                  names_where([](const model::Architecture& a) { return a.stages > 1; }) + " only");
    return;
  }
  const int count = arch.stages;
  if (int(stages.size()) != count)
    throw Error("train: " + flag + " needs the epochs of its " + std::to_string(count) + " stages");
  if (std::accumulate(stages.begin(), stages.end(), 0) != config.epochs) {
    if (!resume) {
      std::string given;
      for (int e : stages) given += (given.empty() ? "" : ",") + std::to_string(e);
      throw Error("train: --stage-epochs " + given + " do not sum to --epochs " + std::to_string(config.epochs));
    }
    stages.back() = config.epochs - std::accumulate(stages.begin(), stages.end() - 1, 0);
  }
  if (stages.back() < 1) {
    throw Error("train: --epochs " + std::to_string(config.epochs) + " leaves " + flag + "'s stage " +
                std::to_string(count) + " no epoch (the stages before it take " +
                std::to_string(std::accumulate(stages.begin(), stages.end() - 1, 0)) + ")");
  }
}

/// The options of the run: on --resume the saved run's (but for threads, and epochs when
/// config.epochs > 0), with `meta` read from its last.pt; checked against the architecture.
TrainOptions run_options(TrainOptions config, bool resume, const model::Collective& group,
                         model::CheckpointMeta& meta) {
  const auto last_path = config.out / "last.pt";
  std::error_code ec;
  if (resume) {
    if (group.rank() == 0) remove_stale_temporaries(config.out);  // a killed run's half-written checkpoint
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
  const int world = group.world_size();
  if (config.batch % world != 0) {
    throw Error("train: --batch " + std::to_string(config.batch) +
                " is the global batch and must divide by the world size " + std::to_string(world));
  }
  config.world_size = world;
  if (config.net.coordinates == "polar" && config.net.residual)
    throw Error("train: --coordinates polar writes points, not offsets from the input: it takes no --residual");
  check_architecture_rules(config, world, resume);
  return config;
}

/// The training and validation pairs, with the targets' diagrams where the loss compares with them.
std::pair<PairTensors, PairTensors> load_data(const TrainOptions& config) {
  PairTensors train_set =
      load_pairs(split_dir(config.data, "train"), config.net.height, config.net.width, config.max_train_frames);
  PairTensors val_set =
      load_pairs(split_dir(config.data, "val"), config.net.height, config.net.width, config.max_val_frames);
  if (config.loss.topology == model::Topology::Matched) {  // the targets' diagrams, once per pair
    // Not the training frames' when clutter changes their targets: the loss computes those per batch.
    if (config.static_clutter <= 0) compute_target_h0(train_set, config.net.scale);
    compute_target_h0(val_set, config.net.scale);
  }
  return {std::move(train_set), std::move(val_set)};
}

model::Generator seeded_network(const TrainOptions& config) {
  torch::manual_seed(config.seed);
  return model::Generator(config.net);
}

/// A run between its epochs.
struct Run {
  Run(const TrainOptions& options, std::shared_ptr<const model::Collective> ranks,
      std::pair<PairTensors, PairTensors> data)
      : config(options),
        group(std::move(ranks)),
        train_set(std::move(data.first)),
        val_set(std::move(data.second)),
        net(seeded_network(config)) {}

  TrainOptions config;
  std::shared_ptr<const model::Collective> group;
  PairTensors train_set, val_set;
  model::Generator net;
  int stage = 0;  // the network's training stage (0 for a network of one)
  model::StageOptimisers optimisers;
  std::vector<torch::Tensor> parameters;  // the network's, once it has its weights: the ranks sum their gradients
  std::mt19937_64 rng;
  model::CheckpointMeta meta;
  TrainResult result;
  double allreduce_seconds = 0;
  std::int64_t steps = 0;

  bool lead() const { return group->rank() == 0; }
  /// Enters `stage` with fresh optimisers.
  void begin_stage(int s) {
    stage = s;
    net.network().begin_stage(stage);
    optimisers = net.network().optimisers(stage, {config.lr, config.weight_decay});
  }
};

/// The weights, optimisers and data order where the run begins: last.pt's on --resume; otherwise
/// fresh (or --init's weights) with --lambda-auto's weights computed.
void start(Run& run, bool resume) {
  run.begin_stage(run.config.stage_of(run.meta.epochs_done));
  run.rng.seed(run.config.seed);
  if (resume) {
    // A run resumed at a stage's first epoch starts that stage's optimiser afresh.
    const int done = run.meta.epochs_done;
    const bool same_stage = done == 0 || run.config.stage_of(done - 1) == run.stage;
    run.meta = model::load_checkpoint(run.config.out / "last.pt", run.net,
                                      same_stage ? run.optimisers.network.get() : nullptr, run.optimisers.critic.get());
    run.net.network().begin_stage(run.stage);  // the loaded weights in the stage's modes (DSLR: E_d from E_s)
    std::istringstream(run.meta.rng_state) >> run.rng;
    for (const auto& r : run.meta.config.value("history", json::array()))
      run.result.history.push_back(EpochRecord::from_json(r));
    return;
  }
  auto& config = run.config;
  if (!config.init.empty()) {  // its weights, a fresh optimiser; the config names it by its absolute path
    (void)model::load_checkpoint(config.init, run.net, nullptr);
    config.init = std::filesystem::absolute(config.init);
  }
  if (config.lambda_auto > 0) {
    // Every rank on the whole first batch, alone: the same weights everywhere, as one process's.
    const Batch first = make_batch(
        run.train_set, torch::arange(std::min<std::int64_t>(config.batch, run.train_set.frames())), config.net.scale);
    auto_lambdas(run.net, first.input, first.target, config.loss, config.lambda_auto);
    if (run.lead()) {
      std::fprintf(stderr,
                   "train: --lambda-auto %g: lambda_out %.4g, lambda_128 %.4g, lambda_512 %.4g, lambda_latent %.4g\n",
                   config.lambda_auto, config.loss.lambda_out, config.loss.lambda_128, config.loss.lambda_512,
                   config.loss.lambda_latent);
    }
  }
}

/// The running means of a stage's terms for the progress line: those the network has (not zero).
std::string progress_text(const LossMeans& m, int stage) {
  char text[240];
  int n = stage ? std::snprintf(text, sizeof text, "stage %d ", stage) : 0;
  n += std::snprintf(text + n, sizeof text - std::size_t(n), "loss %.4g (l1 %.4g", m.total, m.l1);
  auto add = [&](const char* format, auto... values) {
    n += std::snprintf(text + n, sizeof text - std::size_t(n), format, values...);
  };
  if (m.topo_out != 0 || m.topo_128 != 0 || m.topo_512 != 0 || m.topo_latent != 0)
    add(", topo %.3g/%.3g/%.3g/%.3g", m.topo_out, m.topo_128, m.topo_512, m.topo_latent);
  if (m.return_bce != 0) add(", return %.3g", m.return_bce);
  if (m.adversarial != 0) add(", adversarial %.3g", m.adversarial);
  if (m.contrastive != 0) add(", triplet %.3g", m.contrastive);
  if (m.discriminator != 0) add("; discriminator %.3g", m.discriminator);
  add(")");
  return text;
}

/// One optimisation step on a batch: the critic's first, where the network has one.
LossMeans step(Run& run, const Batch& batch) {
  auto& network = run.net.network();
  double critic_value = 0;
  if (run.optimisers.critic) {
    const auto critic = network.critic_loss(batch.input, batch.target);
    run.optimisers.critic->zero_grad();
    critic.total.backward();
    run.optimisers.critic->step();
    critic_value = critic.total.item<double>();
  }
  auto terms = network.training_loss(batch.input, batch.target, run.config.loss, run.stage);
  terms.discriminator = critic_value;
  const LossMeans whole = sum_over_ranks(term_values(terms), *run.group);  // the global batch's
  if (!std::isfinite(whole.total)) return whole;
  auto& adam = *run.optimisers.network;
  adam.zero_grad();
  terms.total.backward();
  if (run.group->distributed()) {
    const auto reduce_start = std::chrono::steady_clock::now();
    run.group->sum_gradients(run.parameters);
    run.allreduce_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - reduce_start).count();
    ++run.steps;
  }
  adam.step();
  return whole;
}

/// Epoch `epoch`'s passes over the training set, then its validation: its record.
EpochRecord train_epoch(Run& run, int epoch, ClutterOptions& clutter) {
  const auto& config = run.config;
  if (config.stage_of(epoch) != run.stage) run.begin_stage(config.stage_of(epoch));  // its modules, new optimisers
  auto& adam = *run.optimisers.network;
  const double lr = run.optimisers.scheduled
                        ? cosine_lr(config.lr, config.min_lr, epoch, config.epochs)
                        : static_cast<torch::optim::AdamOptions&>(adam.param_groups()[0].options()).lr();
  for (auto& group_options : adam.param_groups())
    static_cast<torch::optim::AdamOptions&>(group_options.options()).lr(lr);
  std::vector<std::int64_t> order(static_cast<std::size_t>(run.train_set.frames()));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), run.rng);  // the same permutation on every rank
  const auto shuffled = torch::tensor(order, torch::kInt64);

  const std::int64_t batches = (run.train_set.frames() + config.batch - 1) / config.batch;
  const auto& group = *run.group;
  const std::string rank_label =
      group.distributed() ? "rank " + std::to_string(group.rank()) + "/" + std::to_string(group.world_size()) + " "
                          : "";
  run.net.module()->train();
  LossSums sums;
  Progress progress(rank_label + "train epoch " + std::to_string(epoch + 1) + "/" + std::to_string(config.epochs),
                    std::size_t(batches), "batches");
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t b = 0; b < batches; ++b) {
    const auto index = shuffled.slice(0, b * config.batch, std::min(run.train_set.frames(), (b + 1) * config.batch));
    Batch batch = rank_batch(run.train_set, index, config.net.scale, group);
    if (clutter.per_frame > 0) {
      add_static_clutter(batch.input, batch.target.xyz, batch.target.input_valid, batch.target.static_valid,
                         rank_frames(index, group), epoch, config.net.scale, config.net.height, config.net.width,
                         clutter);
    }
    const LossMeans whole = step(run, batch);
    if (!std::isfinite(whole.total)) {
      fail(config.out, "training diverged: non-finite loss at epoch " + std::to_string(epoch + 1) + " batch " +
                           std::to_string(b + 1) + "; the last good checkpoint is kept in last.pt");
    }
    sums.add(whole);
    progress.update(std::size_t(b + 1), progress_text(sums.means(), run.stage));
  }
  EpochRecord r;
  r.epoch = epoch + 1;
  r.lr = lr;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.scans_per_s = double(run.train_set.frames()) / r.seconds;
  r.train = sums.means();
  calibrate(run.net, run.train_set, config.bn_calibration, config, group);
  r.val = evaluate(run.net, run.val_set, config, group).means();
  char summary[200];
  std::snprintf(summary, sizeof summary, "train %.4g  val %.4g (l1 %.4g)  %.3g scans/s", r.train.total, r.val.total,
                r.val.l1, r.scans_per_s);
  progress.finish(summary);
  return r;
}

/// The epoch's record into the history, and the checkpoints: last.pt, and best.pt when its
/// validation L1 is the best so far.
void end_epoch(Run& run, const EpochRecord& r) {
  auto& meta = run.meta;
  run.result.history.push_back(r);
  json history = json::array();
  for (const auto& h : run.result.history) history.push_back(h.to_json());
  meta.config["history"] = history;
  meta.epochs_done = r.epoch;
  meta.rng_state = rng_text(run.rng);
  if (run.group->distributed()) check_ranks_agree(run.net, meta.rng_state, *run.group, r.epoch);
  // The best checkpoint by reconstruction alone: the topology terms reward small embeddings.
  // A network of stages takes it from its last stage (before it, it is not yet the method).
  const bool best = r.val.l1 < meta.best_val && run.stage == run.config.stage_of(run.config.epochs - 1);
  if (best) meta.best_val = r.val.l1;
  if (!run.lead()) return;
  auto* adam = run.optimisers.network.get();
  auto* critic = run.optimisers.critic.get();
  model::save_checkpoint(run.config.out / "last.pt", run.net, adam, meta, critic);
  if (best) model::save_checkpoint(run.config.out / "best.pt", run.net, adam, meta, critic);
  write_history(run.config.out, run.result.history);
}

}  // namespace

double cosine_lr(double lr, double min_lr, int epoch, int epochs) {
  return min_lr + 0.5 * (lr - min_lr) * (1 + std::cos(kPi * epoch / std::max(1, epochs)));
}

void auto_lambdas(model::Generator& net, const torch::Tensor& input, const model::LossTarget& target,
                  model::LossOptions& loss, double fraction) {
  std::vector<torch::Tensor> saved;
  for (const auto& b : net.module()->buffers()) saved.push_back(b.clone());
  net.module()->train();
  const auto t = net.network().loss_tensors(input, target, loss);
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

TrainResult train(TrainOptions given, bool resume, const std::shared_ptr<const model::Collective>& group_or_null) {
  // What this run's checkpoints must pass when read back (--resume, eval, augment), checked now
  // rather than after hours of training: the options go through config.json's own reader.
  (void)TrainOptions::from_json(given.to_json(), "the training options");
  const auto group = group_or_null ? group_or_null : std::make_shared<const model::Collective>();
  model::CheckpointMeta meta;
  const TrainOptions config = run_options(std::move(given), resume, *group, meta);
  std::optional<OutputFolder> run_folder;  // gone again if the data or the checkpoint fail
  if (group->rank() == 0) run_folder.emplace(config.out);
  const model::ComputeThreads threads(config.threads);
  Run run(config, group, load_data(config));
  run.meta = meta;
  start(run, resume);
  run.parameters = run.net.module()->parameters();
  if (group->distributed()) run.net.set_collective(group);
  run.meta.config = run.config.to_json();
  if (run.lead()) {
    run_folder->keep();
    write_text_atomically(run.config.out / "config.json", run.meta.config.dump(2) + "\n");
  }
  ClutterOptions clutter;  // --static-clutter (train/clutter.hpp)
  clutter.per_frame = run.config.static_clutter;
  clutter.seed = run.config.seed;
  clutter.poles = run.config.clutter_poles;
  for (int epoch = run.meta.epochs_done; epoch < run.config.epochs; ++epoch)
    end_epoch(run, train_epoch(run, epoch, clutter));
  TrainResult result = std::move(run.result);
  result.best_val_l1 = run.meta.best_val;
  for (const auto& r : result.history)
    if (r.val.l1 == run.meta.best_val) result.best_epoch = r.epoch;
  result.allreduce_ms = run.steps ? 1000.0 * run.allreduce_seconds / double(run.steps) : 0.0;
  group->barrier("end of training");  // no rank reports success before rank 0's checkpoint is written
  return result;
}

}  // namespace glidr::train
