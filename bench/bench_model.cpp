// The Torch-linked workloads of `glidr bench` (inference on the real scan, a training step with
// the paper's and the matched topology terms, the dense 64 x 128 setting's inference and training
// step (issue 20), the whole augmentation path, the certified EMD) and
// exact H0 against GUDHI's Rips persistence on the same 2,048 points in 512-d (the
// h0_speedup_vs_gudhi figure: BM_H0_Gudhi's time over BM_H0).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <random>

#include "bench/figures/model_workloads.hpp"
#include "model/checkpoint.hpp"
#include "model/threads.hpp"
#include "oracles/gudhi_h0.hpp"

namespace {

using namespace glidr;

/// A fresh network of seed 0 in eval mode.
model::Generator seeded_network(const model::NetOptions& options) {
  torch::manual_seed(0);
  model::Generator g{options};
  g.module()->eval();
  return g;
}

model::Generator& network() {
  static const model::ComputeThreads threads(2);
  static model::Generator net = seeded_network({});
  return net;
}

void BM_Infer(benchmark::State& state) {
  const auto work = bench::infer_workload(network(), state.range(0) != 0);
  for (auto _ : state) work.run();
}
BENCHMARK(BM_Infer)->Arg(0)->Arg(1)->ArgName("every_pixel_valid")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TrainStep(benchmark::State& state) {
  const auto work = bench::train_workload(network(), state.range(0) ? model::Topology::Matched : model::Topology::Paper);
  for (auto _ : state) work.run();
  network().module()->eval();
  state.counters["scans_per_s"] = benchmark::Counter(8.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainStep)->Arg(0)->Arg(1)->ArgName("matched")->Unit(benchmark::kMillisecond)->UseRealTime();

model::Generator& dense_network() {
  static model::Generator net = [] {
    network();  // its compute threads
    model::NetOptions options;
    options.height = 64;
    return seeded_network(options);
  }();
  return net;
}

void BM_InferDense(benchmark::State& state) {
  const auto work = bench::infer_workload(dense_network(), false);
  for (auto _ : state) work.run();
}
BENCHMARK(BM_InferDense)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TrainStepDense(benchmark::State& state) {
  const auto work = bench::train_workload(dense_network(), state.range(0) ? model::Topology::AuthorsCode : model::Topology::Paper, 4);
  for (auto _ : state) work.run();
  dense_network().module()->eval();
  state.counters["scans_per_s"] = benchmark::Counter(4.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainStepDense)->Arg(0)->Arg(1)->ArgName("authors_code")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DslrTrainSteps(benchmark::State& state) {
  const auto work = bench::dslr_train_workload(8);
  for (auto _ : state) work.run();
  state.counters["scans_per_s"] = benchmark::Counter(work.facts["scans"].get<double>() * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DslrTrainSteps)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Augment(benchmark::State& state) {
  const auto checkpoint = std::filesystem::temp_directory_path() / "glidr-bench-model.pt";
  model::CheckpointMeta meta;
  meta.config = {{"net", model::to_json(network().options())}};
  model::save_checkpoint(checkpoint, network(), nullptr, meta);
  const auto work = bench::augment_workload(checkpoint);
  for (auto _ : state) work.run();
  std::filesystem::remove(checkpoint);
}
BENCHMARK(BM_Augment)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Emd(benchmark::State& state) {
  const auto work = bench::emd_workload();
  for (auto _ : state) work.run();
}
BENCHMARK(BM_Emd)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_H0(benchmark::State& state) {
  const auto work = bench::h0_workload(int(state.range(0)));
  for (auto _ : state) work.run();
}
BENCHMARK(BM_H0)->ArgName("points")->Arg(2048)->Arg(8192)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_H0_Gudhi(benchmark::State& state) {
  std::mt19937_64 rng(3);  // the points of bench::h0_workload
  std::normal_distribution<float> normal;
  std::vector<float> points(2048 * 512);
  for (auto& v : points) v = normal(rng);
  for (auto _ : state) benchmark::DoNotOptimize(test::gudhi_h0_deaths(points.data(), 2048, 512));
}
BENCHMARK(BM_H0_Gudhi)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
