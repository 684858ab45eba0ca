// augment_ms: the whole path for the real 124k-point scan with a default-size GLiDR network;
// emd_ms: the certified EMD of two scan-sized sets.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <random>

#include "augment/augmenter.hpp"
#include "bench_figures.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "metrics/emd.hpp"
#include "shared_data.hpp"

namespace glidr::cli {

void add_augment_figures(nlohmann::json& figures, const std::filesystem::path& checkpoint, int repeats) {
  std::cerr << "bench: augment_ms ...\n";
  const auto scan_path = kitti_sample_sequence() / "velodyne" / "000000.bin";
  const auto out = std::filesystem::temp_directory_path() / ("glidr-bench-augment-" + std::to_string(::getpid()));
  std::filesystem::create_directories(out);
  augment::AugmentOptions options;
  options.threads = 2;
  augment::Augmenter augmenter(checkpoint, options);
  figures["augment_ms"] = median_ms(
      [&] {
        const auto scan = data::read_bin(scan_path);
        const auto a = augmenter.raw_scan(scan);
        data::write_bin(out / "000000.bin", a.points);
        data::write_labels(out / "000000.label", a.mask.labels);
      },
      repeats);
  std::filesystem::remove_all(out);

  std::cerr << "bench: emd_ms ...\n";
  // The real frame's sparse points against a jittered, shuffled copy (0.3 m per axis): the size
  // and structure of an output-target pair.
  const auto image = data::ImageOptions::sparse();
  const auto sparse = data::sparse_scan(data::read_bin(scan_path), image);
  Points3f a, b;
  for (const auto& p : sparse) a.emplace_back(p.x, p.y, p.z);
  b = a;
  std::mt19937 rng(5);
  std::normal_distribution<float> jitter(0.f, 0.3f);
  std::shuffle(b.begin(), b.end(), rng);
  for (auto& p : b) p += Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng));
  metrics::EmdResult r;
  figures["emd_ms"] = median_ms([&] { r = metrics::emd(a, b); }, std::max(3, repeats / 2));
  figures["emd_points"] = a.size();
  figures["emd_certified_gap"] = (r.cost - r.lower_bound) / r.cost;
}

}  // namespace glidr::cli
