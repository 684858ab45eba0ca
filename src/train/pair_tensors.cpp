#include "train/pair_tensors.hpp"

#include <tbb/parallel_for.h>

#include "data/error.hpp"
#include "data/pair_dataset.hpp"

namespace glidr::train {

std::filesystem::path split_dir(const std::filesystem::path& data, const std::string& split) {
  std::error_code ec;
  if (std::filesystem::is_directory(data / "pairs" / split, ec)) return data / "pairs" / split;
  if (std::filesystem::is_directory(data / split, ec)) return data / split;
  fail(data, "has no '" + split + "' split (expected pairs/" + split + "/ or " + split + "/)");
}

PairTensors load_pairs(const std::filesystem::path& dir, int beams, int width, std::int64_t max_frames) {
  const auto dataset = data::open_pair_dataset(dir);
  std::vector<torch::Tensor> dynamic, statics;
  std::int64_t frames = 0;
  for (const auto& file : dataset.files) {
    if (max_frames > 0 && frames >= max_frames) break;
    const auto pairs = data::load_pair_file(file, dataset.layout);
    if (pairs.height % beams != 0 || pairs.width % width != 0) {
      fail(file.dynamic, "image " + std::to_string(pairs.height) + " x " + std::to_string(pairs.width) +
                             " does not divide into the network's " + std::to_string(beams) + " x " + std::to_string(width));
    }
    const std::int64_t beam_stride = pairs.height / beams, col_stride = pairs.width / width;
    auto to_nodes = [&](const std::vector<float>& xyz) {
      auto t = torch::from_blob(const_cast<float*>(xyz.data()), {pairs.count, 3, pairs.height, pairs.width}, torch::kFloat32);
      t = t.slice(2, 0, pairs.height, beam_stride).slice(3, 0, pairs.width, col_stride);  // [n, 3, beams, width]
      return t.permute({0, 2, 3, 1}).reshape({pairs.count, beams * width, 3}).clone();
    };
    dynamic.push_back(to_nodes(pairs.dynamic_xyz));
    statics.push_back(to_nodes(pairs.static_xyz));
    frames += pairs.count;
  }
  PairTensors out;
  out.beams = beams;
  out.width = width;
  out.dynamic_xyz = torch::cat(dynamic);
  out.static_xyz = torch::cat(statics);
  if (max_frames > 0 && out.frames() > max_frames) {
    out.dynamic_xyz = out.dynamic_xyz.slice(0, 0, max_frames).clone();
    out.static_xyz = out.static_xyz.slice(0, 0, max_frames).clone();
  }
  // A pixel has a return when its point is not the origin.
  out.input_valid = out.dynamic_xyz.abs().sum(2).gt(0);
  out.both_valid = out.input_valid & out.static_xyz.abs().sum(2).gt(0);
  if (out.frames() == 0) fail(dir, "split holds no frames");
  return out;
}

void compute_target_h0(PairTensors& data, float scale) {
  data.target_h0.assign(std::size_t(data.frames()), {});
  const auto xyz = (data.static_xyz / scale).contiguous();
  const auto valid = data.both_valid.contiguous();
  const int n = int(xyz.size(1));
  tbb::parallel_for(std::int64_t(0), data.frames(), [&](std::int64_t f) {
    const bool* m = valid[f].data_ptr<bool>();
    const std::vector<bool> keep(m, m + n);
    data.target_h0[std::size_t(f)] = topo::persistence_h0(xyz[f].data_ptr<float>(), n, 3, &keep);
  });
}

}  // namespace glidr::train
