// Model figures: inference against the machine's sgemm floor, exact H0 against GUDHI, and
// training throughput with all three topology terms (the paper's and the matched ones).
#include <ATen/CPUGeneratorImpl.h>
#include <cblas.h>
#include <torch/torch.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include "bench_figures.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "model/checkpoint.hpp"
#include "model/glidr_net.hpp"
#include "model/loss.hpp"
#include "model/threads.hpp"
#include "oracles/gudhi_h0.hpp"
#include "shared_data.hpp"
#include "topo/persistence_h0.hpp"

namespace glidr::cli {
namespace {

/// The real KITTI scan as the network's sparse 16 x 128 input: [1, 2048, 3] normalised and valid.
std::pair<torch::Tensor, torch::Tensor> sample_input(const model::NetOptions& options) {
  const auto image = data::ImageOptions::sparse();
  const auto ri = data::project_image(data::read_bin(kitti_sample_sequence() / "velodyne" / "000000.bin"), nullptr, image).image;
  const auto xyz = data::to_xyz_chw(ri);
  auto t = torch::from_blob(const_cast<float*>(xyz.data()), {3, ri.height * ri.width}, torch::kFloat32).t().contiguous() / options.scale;
  return {t.unsqueeze(0), t.abs().sum(1).gt(0).unsqueeze(0)};
}

/// The same scan with every pixel valid: each empty pixel holds a copy of a random valid point
/// moved by up to 0.25 m along each axis (fixed seed). Inference then runs all N nodes.
torch::Tensor every_pixel_valid(const torch::Tensor& input, const torch::Tensor& valid, const model::NetOptions& options) {
  auto generator = at::detail::createCPUGenerator(1);  // its own: the global seed stays as it was
  const auto kept = valid[0].nonzero().squeeze(1), empty = (~valid[0]).nonzero().squeeze(1);
  const auto source = kept.index({torch::randint(kept.size(0), {empty.size(0)}, generator, torch::kLong)});
  auto full = input.clone();
  full[0].index_put_({empty}, input[0].index({source}) + (torch::rand({empty.size(0), 3}, generator) - 0.5) * 0.5 / options.scale);
  return full;
}

/// Multiply-add FLOPs of one GlidrNet forward over N nodes: the kNN Gram products of every layer,
/// its node-wise linear maps (the neighbour and the node term) and the decoder. Nominal: the full
/// N x N products over all N nodes. Inference does less (each Gram tile once for its symmetric
/// pair, the valid nodes only), so the floor ratio can fall below 1.
double glidr_flops(const model::NetOptions& o, double n) {
  double flops = 0, in = 3;
  for (int width : o.widths) {
    flops += 2 * n * n * in + 2 * n * in * 2 * width;
    in = width;
  }
  for (int hidden : o.decoder) {
    flops += 2 * n * in * hidden;
    in = hidden;
  }
  return flops + 2 * n * in * 3;
}

/// Time of one square sgemm of `flops` FLOPs, both cores (OpenBLAS threads).
double sgemm_ms(double flops, int repeats) {
  const int m = int(std::cbrt(flops / 2));
  std::vector<float> a(std::size_t(m) * m, 1.f), b(std::size_t(m) * m, 0.5f), c(std::size_t(m) * m);
  openblas_set_num_threads(2);
  const double ms = median_ms([&] { cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, m, m, m, 1.f, a.data(), m, b.data(), m, 0.f, c.data(), m); },
                              repeats);
  openblas_set_num_threads(1);
  return ms;
}

}  // namespace

void add_model_figures(nlohmann::json& figures, int repeats) {
  const model::ComputeThreads threads(2);
  torch::manual_seed(0);
  model::NetOptions options;
  model::Generator net(options);
  net.module()->eval();
  const auto [input, valid] = sample_input(options);
  {
    torch::NoGradGuard no_grad;
    std::cerr << "bench: infer_ms ...\n";
    const int infer_repeats = 3 * repeats;  // ~50 ms each: a steadier median for little time
    const double infer = median_ms([&] { net.forward(input, valid); }, infer_repeats);
    figures["infer_ms"] = infer;
    figures["infer_gflop"] = glidr_flops(options, double(input.size(1))) / 1e9;  // all 2,048 nodes
    figures["infer_valid_nodes"] = valid.sum().item<std::int64_t>();  // the ones inference runs
    const double floor = sgemm_ms(glidr_flops(options, double(input.size(1))), infer_repeats);
    figures["infer_floor_ratio"] = infer / floor;
    const auto full = every_pixel_valid(input, valid, options);
    const auto all = torch::ones_like(valid);
    const double infer_all = median_ms([&] { net.forward(full, all); }, infer_repeats);
    figures["infer_all_valid_ms"] = infer_all;  // a scan with a return in every pixel
    figures["infer_all_valid_floor_ratio"] = infer_all / floor;
    // The kernels OpenBLAS chose for this CPU (OPENBLAS_CORETYPE overrides it): the floor's speed.
    figures["blas_core"] = openblas_get_corename();
  }
  {  // The same network behind the whole augmentation path.
    const auto checkpoint = std::filesystem::temp_directory_path() / ("glidr-bench-" + std::to_string(::getpid()) + ".pt");
    model::CheckpointMeta meta;
    meta.config = {{"net", model::to_json(options)}};
    model::save_checkpoint(checkpoint, net, nullptr, meta);
    add_augment_figures(figures, checkpoint, repeats);
    std::filesystem::remove(checkpoint);
  }

  std::cerr << "bench: h0_ms, h0_speedup_vs_gudhi ...\n";
  std::mt19937_64 rng(3);
  std::normal_distribution<float> normal;
  std::vector<float> points(2048 * 512);
  for (auto& v : points) v = normal(rng);
  openblas_set_num_threads(2);  // standalone use: the Gram product on both cores
  const double ours = median_ms([&] { topo::persistence_h0(points.data(), 2048, 512); }, repeats);
  openblas_set_num_threads(1);
  const auto start = std::chrono::steady_clock::now();
  test::gudhi_h0_deaths(points.data(), 2048, 512);
  const double gudhi = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  figures["h0_ms"] = ours;
  figures["h0_gudhi_ms"] = gudhi;
  figures["h0_speedup_vs_gudhi"] = gudhi / ours;

  // Training: batch 8 of the scan with a little noise, the paper's three terms and the matched ones.
  net.module()->train();
  torch::optim::Adam adam(net.module()->parameters(), torch::optim::AdamOptions(1e-3).weight_decay(1e-4));
  const auto batch = input.repeat({8, 1, 1}) + 0.001 * torch::randn({8, input.size(1), 3});
  const auto batch_valid = valid.repeat({8, 1});
  model::LossTarget target{batch, batch_valid, batch_valid, {}};
  std::vector<topo::H0Result> target_h0;  // computed once per pair in training
  for (std::int64_t b = 0; b < 8; ++b) target_h0.push_back(model::target_h0(batch[b], batch_valid[b]));
  for (const auto& h0 : target_h0) target.h0.push_back(&h0);
  for (const auto& [name, topology] : {std::pair{"train_scans_per_s", model::Topology::Paper},
                                       {"train_scans_per_s_matched", model::Topology::Matched}}) {
    std::cerr << "bench: " << name << " ...\n";
    model::LossOptions loss;
    loss.topology = topology;
    const double step = median_ms(
        [&] {
          const auto terms = model::glidr_loss(net.forward(batch, batch_valid), target, loss);
          adam.zero_grad();
          terms.total.backward();
          adam.step();
        },
        std::max(5, repeats / 2));
    figures[name] = 8.0 / (step / 1000.0);
  }
}

}  // namespace glidr::cli
