#include "eval/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "augment/augmenter.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/pair_dataset.hpp"

namespace glidr::eval {
namespace {

std::string setting_name(int height, int width) {
  if (height == 16 && width == 128) return "sparse";
  if (height == 64 && width == 128) return "dense";
  return std::to_string(height) + "x" + std::to_string(width);
}

/// One batch of pairs at a model's image size, node-major [B, N, 3] metres.
struct Batch {
  int count = 0, height = 0, width = 0;
  std::vector<float> input, target;
  std::vector<std::uint8_t> input_valid, both_valid;
};

Batch sparsify_batch(const data::PairArrays& pairs, int first, int count, int height, int width,
                     const std::filesystem::path& file) {
  if (pairs.height % height != 0 || pairs.width % width != 0) {
    fail(file, "image " + std::to_string(pairs.height) + " x " + std::to_string(pairs.width) +
                   " does not divide into a model's " + std::to_string(height) + " x " + std::to_string(width));
  }
  const int beam_stride = pairs.height / height, col_stride = pairs.width / width;
  const std::size_t plane = std::size_t(pairs.height) * pairs.width;
  Batch b;
  b.count = count;
  b.height = height;
  b.width = width;
  const std::size_t n = std::size_t(height) * std::size_t(width);
  b.input.resize(std::size_t(count) * n * 3);
  b.target.resize(b.input.size());
  b.input_valid.resize(std::size_t(count) * n);
  b.both_valid.resize(b.input_valid.size());
  for (int k = 0; k < count; ++k) {
    const auto input = nodes_from_chw(pairs.dynamic_xyz.data() + std::size_t(first + k) * 3 * plane, pairs.height,
                                      pairs.width, beam_stride, col_stride);
    const auto target = nodes_from_chw(pairs.static_xyz.data() + std::size_t(first + k) * 3 * plane, pairs.height,
                                       pairs.width, beam_stride, col_stride);
    const std::size_t base = std::size_t(k) * n;
    std::copy(input.xyz.begin(), input.xyz.end(), b.input.begin() + std::ptrdiff_t(3 * base));
    std::copy(target.xyz.begin(), target.xyz.end(), b.target.begin() + std::ptrdiff_t(3 * base));
    for (std::size_t p = 0; p < n; ++p) {
      b.input_valid[base + p] = input.valid[p];
      b.both_valid[base + p] = input.valid[p] && target.valid[p];
    }
  }
  return b;
}

/// The mask of one scan's input points against its output (`empty`: input pixels the method says
/// have no static return), and its ground truth.
void score_mask(const Batch& b, int k, const std::vector<float>& output, const std::vector<std::uint8_t>& empty,
                const EvalOptions& options, mask::MaskQuality& quality) {
  const std::size_t n = std::size_t(b.height) * b.width, base = k * n;
  Scan points;
  mask::PixelCoordinates where;
  std::vector<std::uint32_t> truth;
  for (std::size_t p = 0; p < n; ++p) {
    if (!b.input_valid[base + p]) continue;
    const float* in = b.input.data() + 3 * (base + p);
    const float* st = b.target.data() + 3 * (base + p);
    points.push_back({in[0], in[1], in[2], 0.f});
    where.u.push_back(float(p % std::size_t(b.width)));
    where.v.push_back(float(p / std::size_t(b.width)));
    const double in_range = std::sqrt(double(in[0]) * in[0] + double(in[1]) * in[1] + double(in[2]) * in[2]);
    const double target_range = std::sqrt(double(st[0]) * st[0] + double(st[1]) * st[1] + double(st[2]) * st[2]);
    const bool dynamic = !b.both_valid[base + p] || in_range < target_range - options.changed_m;
    truth.push_back(dynamic ? 252u /* moving-car: a movable class */ : 40u /* road */);
  }
  std::vector<std::uint8_t> has_point(n);
  for (std::size_t p = 0; p < n; ++p) has_point[p] = b.input_valid[base + p] && !empty[base + p];
  // The points are the input's own nodes, each at its pixel: the input's support is the point itself.
  const mask::StaticScan image{
      {output.data() + 3 * base, has_point.data(), b.height, b.width}, empty.data() + base, {}};
  quality.add(mask::dynamic_mask(points, where, image, options.mask).labels, truth);
}

/// A method's output on a batch: the model's, or the static target itself (empty where it has no
/// return) for `target`, or the input for `identity`.
augment::Inference method_output(const std::string& name, augment::Augmenter* model, const Batch& batch) {
  if (model) return model->infer(batch.input, batch.input_valid, batch.count);
  std::vector<std::uint8_t> empty(batch.input_valid.size(), 0);
  if (name != "target") return {batch.input, empty};
  for (std::size_t p = 0; p < empty.size(); ++p) empty[p] = batch.input_valid[p] && !batch.both_valid[p];
  return {batch.target, empty};
}

}  // namespace

std::vector<ModelSpec> parse_model_list(const std::string& list) {
  std::vector<ModelSpec> models;
  std::set<std::string> names = {"identity", "target"};
  std::size_t start = 0;
  while (start <= list.size() && !list.empty()) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, end - start);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw Error("--models: '" + item + "' is not NAME=CHECKPOINT");
    }
    ModelSpec m{item.substr(0, eq), item.substr(eq + 1)};
    if (!names.insert(m.name).second)
      throw Error("--models: the name '" + m.name + "' is used twice (or is 'identity' or 'target')");
    models.push_back(m);
    start = end + 1;
  }
  return models;
}

EvalResult evaluate(const EvalOptions& options) {
  const auto dataset = data::open_pair_dataset(options.split_dir);
  struct Method {
    std::string name, setting;
    std::unique_ptr<augment::Augmenter> model;  // null: identity or target
    int height, width;
    metrics::MetricAccumulator metrics;
    MethodResult result;
  };
  std::vector<Method> methods;
  std::set<std::pair<int, int>> sizes;
  for (const auto& spec : options.models) {
    augment::AugmentOptions a;
    a.threads = options.threads;
    auto model = std::make_unique<augment::Augmenter>(spec.checkpoint, a);
    const int h = model->height(), w = model->width();
    sizes.insert({h, w});
    methods.push_back(
        {spec.name, setting_name(h, w), std::move(model), h, w, metrics::MetricAccumulator(options.metrics), {}});
  }
  if (sizes.empty()) sizes.insert({options.height, options.width});
  for (const auto& [h, w] : sizes) {
    methods.push_back({"identity", setting_name(h, w), nullptr, h, w, metrics::MetricAccumulator(options.metrics), {}});
    if (options.with_target) {
      methods.push_back({"target", setting_name(h, w), nullptr, h, w, metrics::MetricAccumulator(options.metrics), {}});
    }
  }

  Progress progress("eval", dataset.files.size(), "files");
  std::int64_t frames = 0;
  for (std::size_t f = 0; f < dataset.files.size(); ++f) {
    if (options.max_frames > 0 && frames >= options.max_frames) break;
    const auto pairs = data::load_pair_file(dataset.files[f], dataset.layout);
    int count = pairs.count;
    if (options.max_frames > 0) count = int(std::min<std::int64_t>(count, options.max_frames - frames));
    // Within a file too: a split can be one file of hundreds of frames (the dense test split: 25 min).
    Progress file_progress("eval " + dataset.files[f].dynamic.lexically_relative(options.split_dir).string(),
                           std::size_t(count), "frames");
    for (int first = 0; first < count; first += options.batch) {
      const int b = std::min(options.batch, count - first);
      // One sparsified batch per image size, shared by the methods of that setting.
      std::map<std::pair<int, int>, Batch> batches;
      for (auto& m : methods) {
        auto it = batches.find({m.height, m.width});
        if (it == batches.end()) {
          it = batches
                   .emplace(std::pair{m.height, m.width},
                            sparsify_batch(pairs, first, b, m.height, m.width, dataset.files[f].dynamic))
                   .first;
        }
        const Batch& batch = it->second;
        const auto start = std::chrono::steady_clock::now();
        const augment::Inference inference = method_output(m.name, m.model.get(), batch);
        if (m.model)
          m.result.infer_ms +=
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        const auto& output = inference.xyz;
        const std::size_t n = std::size_t(m.height) * m.width;
        std::vector<NodeImageView> outputs, targets;
        std::vector<std::vector<std::uint8_t>> valids;
        for (int k = 0; k < b; ++k) {
          outputs.push_back({output.data() + 3 * k * n, nullptr, m.height, m.width});
          targets.push_back({batch.target.data() + 3 * k * n, nullptr, m.height, m.width});
          valids.emplace_back(batch.both_valid.begin() + std::ptrdiff_t(k * n),
                              batch.both_valid.begin() + std::ptrdiff_t((k + 1) * n));
        }
        m.metrics.add_batch(outputs, targets, valids);
        for (int k = 0; k < b; ++k) {
          mask::MaskQuality scan_mask;
          score_mask(batch, k, output, inference.empty, options, scan_mask);
          m.result.mask.true_positive += scan_mask.true_positive;
          m.result.mask.false_positive += scan_mask.false_positive;
          m.result.mask.false_negative += scan_mask.false_negative;
          m.result.mask.points += scan_mask.points;
          m.result.mask_per_scan.push_back(scan_mask);
        }
        m.result.frames += b;
      }
      frames += b;
      file_progress.update(std::size_t(first + b));
    }
    file_progress.finish();
    progress.update(f + 1, std::to_string(frames) + " frames");
  }
  progress.finish(std::to_string(frames) + " frames");
  if (frames == 0) fail(options.split_dir, "split holds no frames");

  EvalResult result;
  for (auto& m : methods) {
    m.result.values = m.metrics.finish();
    m.result.per_scan = m.metrics.per_scan();
    if (m.result.frames > 0) m.result.infer_ms /= double(m.result.frames);
    result[m.setting][m.name] = m.result;
  }
  return result;
}

}  // namespace glidr::eval
