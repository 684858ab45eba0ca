#include "train/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "data/atomic_file.hpp"
#include "data/chart.hpp"
#include "data/error.hpp"
#include "data/progress.hpp"
#include "model/checkpoint.hpp"
#include "model/threads.hpp"
#include "train/pair_tensors.hpp"

namespace glidr::train {
namespace {

using nlohmann::json;

struct Batch {
  torch::Tensor input, target, valid;  // normalised [B, N, 3], [B, N, 3], [B, N]
};

Batch make_batch(const PairTensors& data, const torch::Tensor& index, float scale) {
  return {data.dynamic_xyz.index_select(0, index) / scale, data.static_xyz.index_select(0, index) / scale,
          data.valid.index_select(0, index)};
}

struct Sums {
  double total = 0, l1 = 0, topo_out = 0, topo_128 = 0, topo_512 = 0;
  int batches = 0;
  void add(const model::LossTerms& t) {
    total += t.total.item<double>();
    l1 += t.l1;
    topo_out += t.topo_out;
    topo_128 += t.topo_128;
    topo_512 += t.topo_512;
    ++batches;
  }
  double mean(double v) const { return batches ? v / batches : 0.0; }
};

json record_json(const EpochRecord& r) {
  return {{"epoch", r.epoch},         {"lr", r.lr},                   {"seconds", r.seconds},
          {"scans_per_s", r.scans_per_s}, {"train_total", r.train_total}, {"train_l1", r.train_l1},
          {"train_topo_out", r.train_topo_out}, {"train_topo_128", r.train_topo_128}, {"train_topo_512", r.train_topo_512},
          {"val_total", r.val_total}, {"val_l1", r.val_l1},           {"val_topo_out", r.val_topo_out},
          {"val_topo_128", r.val_topo_128}, {"val_topo_512", r.val_topo_512}};
}

EpochRecord record_from_json(const json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch");
  r.lr = j.at("lr");
  r.seconds = j.at("seconds");
  r.scans_per_s = j.at("scans_per_s");
  r.train_total = j.at("train_total");
  r.train_l1 = j.at("train_l1");
  r.train_topo_out = j.at("train_topo_out");
  r.train_topo_128 = j.at("train_topo_128");
  r.train_topo_512 = j.at("train_topo_512");
  r.val_total = j.at("val_total");
  r.val_l1 = j.at("val_l1");
  r.val_topo_out = j.at("val_topo_out");
  r.val_topo_128 = j.at("val_topo_128");
  r.val_topo_512 = j.at("val_topo_512");
  return r;
}

void write_history(const std::filesystem::path& out, const std::vector<EpochRecord>& history) {
  std::ostringstream csv;
  csv << "epoch,lr,seconds,scans_per_s,train_total,train_l1,train_topo_out,train_topo_128,train_topo_512,"
         "val_total,val_l1,val_topo_out,val_topo_128,val_topo_512\n";
  for (const auto& r : history) {
    csv << r.epoch << ',' << r.lr << ',' << r.seconds << ',' << r.scans_per_s << ',' << r.train_total << ',' << r.train_l1
        << ',' << r.train_topo_out << ',' << r.train_topo_128 << ',' << r.train_topo_512 << ',' << r.val_total << ','
        << r.val_l1 << ',' << r.val_topo_out << ',' << r.val_topo_128 << ',' << r.val_topo_512 << '\n';
  }
  write_text_atomically(out / "losses.csv", csv.str());
  std::vector<data::Series> series(4);
  series[0] = {"train total", {}, {31, 119, 180}};
  series[1] = {"val total", {}, {255, 127, 14}};
  series[2] = {"train l1", {}, {44, 160, 44}};
  series[3] = {"val l1", {}, {214, 39, 40}};
  for (const auto& r : history) {
    series[0].values.push_back(r.train_total);
    series[1].values.push_back(r.val_total);
    series[2].values.push_back(r.train_l1);
    series[3].values.push_back(r.val_l1);
  }
  data::write_png(out / "losses.png", data::line_chart("GLIDR TRAINING LOSS", "EPOCH", series, true));
}

/// Mean loss terms over `data` in evaluation mode.
Sums evaluate(model::Generator& net, const PairTensors& data, const TrainConfig& config) {
  torch::NoGradGuard no_grad;
  net.module()->eval();
  Sums sums;
  for (std::int64_t start = 0; start < data.frames(); start += config.batch) {
    const auto index = torch::arange(start, std::min(data.frames(), start + config.batch));
    const Batch b = make_batch(data, index, config.net.scale);
    sums.add(model::glidr_loss(net.forward(b.input, b.valid), b.target, b.valid, config.loss));
  }
  return sums;
}

std::string rng_text(const std::mt19937_64& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

}  // namespace

double cosine_lr(double lr, double min_lr, int epoch, int epochs) {
  constexpr double kPi = 3.14159265358979323846;
  return min_lr + 0.5 * (lr - min_lr) * (1 + std::cos(kPi * epoch / std::max(1, epochs)));
}

json TrainConfig::to_json() const {
  return {{"data", data.string()},
          {"epochs", epochs},
          {"batch", batch},
          {"lr", lr},
          {"weight_decay", weight_decay},
          {"min_lr", min_lr},
          {"max_train_frames", max_train_frames},
          {"max_val_frames", max_val_frames},
          {"seed", seed},
          {"net", model::to_json(net)},
          {"loss", {{"topology", loss.topology}, {"lambda_out", loss.lambda_out}, {"lambda_128", loss.lambda_128},
                    {"lambda_512", loss.lambda_512}, {"norm", loss.norm == model::LossNorm::Scan ? "scan" : "element"}}}};
}

TrainConfig TrainConfig::from_json(const json& j, const std::filesystem::path& source) {
  TrainConfig c;
  try {
    using model::bounded_int;
    using model::bounded_number;
    c.data = j.at("data").get<std::string>();
    c.epochs = int(bounded_int(j, "epochs", 0, 1 << 20));
    c.batch = int(bounded_int(j, "batch", 1, 1 << 16));
    c.lr = bounded_number(j, "lr", 0, 1e3);
    c.weight_decay = bounded_number(j, "weight_decay", 0, 1e3);
    c.min_lr = bounded_number(j, "min_lr", 0, 1e3);
    c.max_train_frames = decltype(c.max_train_frames)(bounded_int(j, "max_train_frames", 0, 1LL << 40));
    c.max_val_frames = decltype(c.max_val_frames)(bounded_int(j, "max_val_frames", 0, 1LL << 40));
    c.seed = decltype(c.seed)(bounded_int(j, "seed", 0, std::numeric_limits<long long>::max()));
    c.net = model::net_options_from_json(j.at("net"), source);
    const auto& l = j.at("loss");
    c.loss.topology = l.at("topology").get<bool>();
    c.loss.lambda_out = bounded_number(l, "lambda_out", 0, 1e6);
    c.loss.lambda_128 = bounded_number(l, "lambda_128", 0, 1e6);
    c.loss.lambda_512 = bounded_number(l, "lambda_512", 0, 1e6);
    c.loss.norm = model::parse_loss_norm(l.at("norm").get<std::string>());
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(source, std::string("bad training config (") + e.what() + ")");
  }
  return c;
}

TrainResult train(TrainConfig config, bool resume) {
  const auto last_path = config.out / "last.pt", best_path = config.out / "best.pt";
  std::error_code ec;
  model::CheckpointMeta meta;
  if (resume) {
    remove_stale_temporaries(config.out);  // a killed run's half-written checkpoint
    meta = model::read_checkpoint_meta(last_path);
    TrainConfig saved = TrainConfig::from_json(meta.config, last_path);
    saved.out = config.out;
    saved.epochs = config.epochs;
    saved.threads = config.threads;
    config = saved;
  } else if (std::filesystem::exists(last_path, ec)) {
    fail(config.out, "already holds a run (last.pt); use --resume to continue it or choose another --out");
  }
  if (config.batch < 1 || config.epochs < 1) throw Error("train: --batch and --epochs must be positive");
  OutputFolder run_folder(config.out);  // gone again if the data or the checkpoint fail
  const model::ComputeThreads threads(config.threads);

  const PairTensors train_set = load_pairs(split_dir(config.data, "train"), config.net.height, config.net.width, config.max_train_frames);
  const PairTensors val_set = load_pairs(split_dir(config.data, "val"), config.net.height, config.net.width, config.max_val_frames);

  torch::manual_seed(config.seed);
  model::Generator net(config.net);
  torch::optim::Adam adam(net.module()->parameters(), torch::optim::AdamOptions(config.lr).weight_decay(config.weight_decay));
  std::mt19937_64 rng(config.seed);
  TrainResult result;
  if (resume) {
    meta = model::load_checkpoint(last_path, net, &adam);
    std::istringstream(meta.rng_state) >> rng;
    for (const auto& r : meta.config.value("history", json::array())) result.history.push_back(record_from_json(r));
  }
  run_folder.keep();
  meta.config = config.to_json();
  write_text_atomically(config.out / "config.json", meta.config.dump(2) + "\n");

  const std::int64_t batches = (train_set.frames() + config.batch - 1) / config.batch;
  for (int epoch = meta.epochs_done; epoch < config.epochs; ++epoch) {
    const double lr = cosine_lr(config.lr, config.min_lr, epoch, config.epochs);
    for (auto& group : adam.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    std::vector<std::int64_t> order(static_cast<std::size_t>(train_set.frames()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    const auto shuffled = torch::tensor(order, torch::kInt64);

    net.module()->train();
    Sums sums;
    Progress progress("train epoch " + std::to_string(epoch + 1) + "/" + std::to_string(config.epochs), std::size_t(batches), "batches");
    const auto start = std::chrono::steady_clock::now();
    for (std::int64_t b = 0; b < batches; ++b) {
      const auto index = shuffled.slice(0, b * config.batch, std::min(train_set.frames(), (b + 1) * config.batch));
      const Batch batch = make_batch(train_set, index, config.net.scale);
      const auto terms = model::glidr_loss(net.forward(batch.input, batch.valid), batch.target, batch.valid, config.loss);
      if (!std::isfinite(terms.total.item<double>())) {
        fail(config.out, "training diverged: non-finite loss at epoch " + std::to_string(epoch + 1) + " batch " +
                             std::to_string(b + 1) + "; the last good checkpoint is kept in last.pt");
      }
      adam.zero_grad();
      terms.total.backward();
      adam.step();
      sums.add(terms);
      char extra[160];
      std::snprintf(extra, sizeof extra, "loss %.4g (l1 %.4g, topo %.3g/%.3g/%.3g)", sums.mean(sums.total), sums.mean(sums.l1),
                    sums.mean(sums.topo_out), sums.mean(sums.topo_128), sums.mean(sums.topo_512));
      progress.update(std::size_t(b + 1), extra);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const Sums val = evaluate(net, val_set, config);
    EpochRecord r;
    r.epoch = epoch + 1;
    r.lr = lr;
    r.seconds = seconds;
    r.scans_per_s = double(train_set.frames()) / seconds;
    r.train_total = sums.mean(sums.total);
    r.train_l1 = sums.mean(sums.l1);
    r.train_topo_out = sums.mean(sums.topo_out);
    r.train_topo_128 = sums.mean(sums.topo_128);
    r.train_topo_512 = sums.mean(sums.topo_512);
    r.val_total = val.mean(val.total);
    r.val_l1 = val.mean(val.l1);
    r.val_topo_out = val.mean(val.topo_out);
    r.val_topo_128 = val.mean(val.topo_128);
    r.val_topo_512 = val.mean(val.topo_512);
    result.history.push_back(r);
    char summary[200];
    std::snprintf(summary, sizeof summary, "train %.4g  val %.4g (l1 %.4g)  %.2f scans/s", r.train_total, r.val_total, r.val_l1, r.scans_per_s);
    progress.finish(summary);

    json history = json::array();
    for (const auto& h : result.history) history.push_back(record_json(h));
    meta.config["history"] = history;
    meta.epochs_done = epoch + 1;
    meta.rng_state = rng_text(rng);
    const bool best = r.val_total < meta.best_val;
    if (best) meta.best_val = r.val_total;
    model::save_checkpoint(last_path, net, &adam, meta);
    if (best) model::save_checkpoint(best_path, net, &adam, meta);
    write_history(config.out, result.history);
  }
  result.best_val = meta.best_val;
  for (const auto& r : result.history)
    if (r.val_total == meta.best_val) result.best_epoch = r.epoch;
  return result;
}

}  // namespace glidr::train
