#include "augment/augmenter.hpp"

#include <torch/torch.h>

#include <chrono>

#include "augment/ensemble.hpp"
#include "core/error.hpp"
#include "data/scan_order.hpp"
#include "model/checkpoint.hpp"
#include "model/threads.hpp"

namespace glidr::augment {

struct Augmenter::Model {
  model::ComputeThreads threads;
  std::vector<model::Generator> nets;  // one, or an ensemble's members (augment/ensemble.hpp)
  Model(const std::filesystem::path& checkpoint, int thread_count) : threads(thread_count) {
    for (const auto& member : ensemble_members(checkpoint)) {
      if (!is_ensemble_manifest(checkpoint)) {
        nets.push_back(model::load_generator(member));
      } else {  // a member's failure: its own line after the manifest's name, of the same kind
        try {
          nets.push_back(model::load_generator(member));
        } catch (const IoError& e) {
          fail_io(checkpoint, std::string("ensemble member: ") + e.what());
        } catch (const Error& e) {
          fail(checkpoint, std::string("ensemble member: ") + e.what());
        }
      }
      const auto& first = nets.front().options();
      const auto& last = nets.back().options();
      if (last.height != first.height || last.width != first.width) {
        fail(checkpoint, "member " + member.string() + " takes " + std::to_string(last.height) + " x " +
                             std::to_string(last.width) + " images, the first " + std::to_string(first.height) + " x " +
                             std::to_string(first.width));
      }
    }
  }
  const model::NetOptions& options() const { return nets.front().options(); }
};

Augmenter::Augmenter(const std::filesystem::path& checkpoint, AugmentOptions options)
    : model_(std::make_unique<Model>(checkpoint, options.threads)), options_(std::move(options)) {
  auto& image = options_.image;
  const int full_height = image.height > 0 ? image.height : image.sensor.beams;
  const int full_width = image.width > 0 ? image.width : image.sensor.columns;
  if (image.beam_stride == 1 && image.col_stride == 1 && full_height % height() == 0 && full_width % width() == 0) {
    image.beam_stride = full_height / height();
    image.col_stride = full_width / width();
  }
  if (full_height / image.beam_stride != height() || full_width / image.col_stride != width()) {
    fail(checkpoint, "the model takes " + std::to_string(height()) + " x " + std::to_string(width()) + " images, but " +
                         std::to_string(full_height) + " x " + std::to_string(full_width) + " with strides " +
                         std::to_string(image.beam_stride) + " and " + std::to_string(image.col_stride) + " gives " +
                         std::to_string(full_height / image.beam_stride) + " x " +
                         std::to_string(full_width / image.col_stride));
  }
}

Augmenter::~Augmenter() = default;

int Augmenter::height() const { return model_->options().height; }
int Augmenter::width() const { return model_->options().width; }

Inference Augmenter::infer(const std::vector<float>& xyz, const std::vector<std::uint8_t>& valid, int batch) {
  const std::int64_t n = std::int64_t(height()) * width();
  if (std::int64_t(xyz.size()) != batch * n * 3 || std::int64_t(valid.size()) != batch * n) {
    throw Error("augment: " + std::to_string(batch) + " images of " + std::to_string(n) + " nodes expected");
  }
  torch::NoGradGuard no_grad;
  const auto points = torch::from_blob(const_cast<float*>(xyz.data()), {batch, n, 3}, torch::kFloat32);
  const auto mask =
      torch::from_blob(const_cast<std::uint8_t*>(valid.data()), {batch, n}, torch::kUInt8).to(torch::kBool);
  std::vector<Inference> members;
  for (auto& net : model_->nets) {
    const float scale = net.options().scale;
    const auto net_output = net.forward(points / scale, mask);
    const auto output = (net_output.xyz * scale).contiguous();
    Inference& result = members.emplace_back();
    result.xyz.assign(output.data_ptr<float>(), output.data_ptr<float>() + output.numel());
    result.empty.assign(std::size_t(batch * n), 0);
    if (net_output.return_logit.defined()) {  // logit < 0: p(return) < 1/2
      const auto empty = (mask & net_output.return_logit.lt(0)).to(torch::kUInt8).contiguous();
      result.empty.assign(empty.data_ptr<std::uint8_t>(), empty.data_ptr<std::uint8_t>() + empty.numel());
    }
  }
  return median_of_members(std::move(members));
}

Augmented Augmenter::finish(const data::RangeImage& sparse, const Scan& points, const mask::PixelCoordinates& where) {
  Augmented a;
  a.input = data::to_node_image(sparse);
  const auto start = std::chrono::steady_clock::now();
  auto inference = infer(a.input.xyz, a.input.valid, 1);
  a.infer_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  a.output.height = a.input.height;
  a.output.width = a.input.width;
  a.output.xyz = std::move(inference.xyz);
  a.empty = std::move(inference.empty);
  a.output.valid.resize(a.empty.size());
  for (std::size_t p = 0; p < a.empty.size(); ++p) {
    a.output.valid[p] = a.input.valid[p] && !a.empty[p];
    if (!a.output.valid[p]) continue;
    const float* q = a.output.xyz.data() + 3 * p;
    a.points.push_back({q[0], q[1], q[2], sparse.intensity[p]});
  }
  const mask::StaticScan static_scan{a.output.view(), a.empty.data(), a.input.view()};
  a.mask = mask::dynamic_mask(points, where, static_scan, options_.mask);
  // The input nodes' own labels (for the SLAM inputs), each at its pixel.
  Scan nodes;
  mask::PixelCoordinates at;
  for (std::size_t p = 0; p < a.input.valid.size(); ++p) {
    if (!a.input.valid[p]) continue;
    nodes.push_back({a.input.xyz[3 * p], a.input.xyz[3 * p + 1], a.input.xyz[3 * p + 2], sparse.intensity[p]});
    at.u.push_back(float(p % std::size_t(a.input.width)));
    at.v.push_back(float(p / std::size_t(a.input.width)));
  }
  // Without the object voting: the sparse image's nodes are metres apart, too far for its voxels, and the SLAM inputs
  // were measured with each node's own test (docs/RESULTS.md).
  mask::MaskOptions node_options = options_.mask;
  node_options.objects.rule = mask::ObjectRule::None;
  const auto node_mask = mask::dynamic_mask(nodes, at, static_scan, node_options);
  a.input_intensity.assign(sparse.intensity.begin(), sparse.intensity.end());
  a.node_labels.assign(a.input.valid.size(), mask::kUnlabelled);
  for (std::size_t p = 0, k = 0; p < a.input.valid.size(); ++p)
    if (a.input.valid[p]) a.node_labels[p] = node_mask.labels[k++];
  return a;
}

Augmented Augmenter::raw_scan(const Scan& scan, RowFallback fallback) {
  data::ImageOptions image = options_.image;
  data::Projection projection;
  std::string by_elevation;
  try {
    projection = data::project_image(scan, nullptr, image);
  } catch (const data::ScanOrderError& e) {
    if (fallback == RowFallback::Refuse) throw;
    by_elevation = e.what();
    image = image.by_elevation();
    projection = data::project_image(scan, nullptr, image);
  }
  auto a = finish(projection.image, scan, mask::sparse_coordinates(scan, image, &projection.lasers));
  a.stats = projection.stats;
  a.by_elevation = std::move(by_elevation);
  return a;
}

Augmented Augmenter::range_image(const data::RangeImage& image) {
  if (image.height % height() != 0 || image.width % width() != 0) {
    throw Error("augment: a " + std::to_string(image.height) + " x " + std::to_string(image.width) +
                " image does not divide into the model's " + std::to_string(height()) + " x " +
                std::to_string(width()));
  }
  const auto sparse = data::sparsify(image, image.height / height(), image.width / width());
  // The sparse image's own points, each at its pixel.
  Scan points;
  mask::PixelCoordinates where;
  for (int p = 0; p < sparse.pixels(); ++p) {
    if (!sparse.has_return(p)) continue;
    points.push_back({sparse.x[p], sparse.y[p], sparse.z[p], sparse.intensity[p]});
    where.u.push_back(float(p % sparse.width));
    where.v.push_back(float(p / sparse.width));
  }
  return finish(sparse, points, where);
}

}  // namespace glidr::augment
