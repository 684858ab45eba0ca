#include "train/pair_tensors.hpp"

#include <tbb/parallel_for.h>

#include <tuple>

#include "core/error.hpp"
#include "core/node_image.hpp"
#include "data/pair_dataset.hpp"

namespace glidr::train {

std::filesystem::path split_dir(const std::filesystem::path& data, const std::string& split) {
  std::error_code ec;
  if (std::filesystem::is_directory(data / "pairs" / split, ec)) return data / "pairs" / split;
  if (std::filesystem::is_directory(data / split, ec)) return data / split;
  fail(data, "has no '" + split + "' split (expected pairs/" + split + "/ or " + split + "/)");
}

PairTensors load_pairs(const std::filesystem::path& dir, int height, int width, std::int64_t max_frames) {
  const auto dataset = data::open_pair_dataset(dir);
  std::vector<float> dynamic, statics;
  std::vector<std::uint8_t> dynamic_valid, static_valid;
  std::int64_t frames = 0;
  for (const auto& file : dataset.files) {
    if (max_frames > 0 && frames >= max_frames) break;
    const auto pairs = data::load_pair_file(file, dataset.layout);
    if (pairs.height % height != 0 || pairs.width % width != 0) {
      fail(file.dynamic, "image " + std::to_string(pairs.height) + " x " + std::to_string(pairs.width) +
                             " does not divide into the network's " + std::to_string(height) + " x " +
                             std::to_string(width));
    }
    const int beam_stride = pairs.height / height, col_stride = pairs.width / width;
    const std::size_t plane = 3 * std::size_t(pairs.height) * std::size_t(pairs.width);
    for (int i = 0; i < pairs.count && (max_frames <= 0 || frames < max_frames); ++i, ++frames) {
      for (auto [source, xyz, valid] :
           {std::tuple{&pairs.dynamic_xyz, &dynamic, &dynamic_valid}, {&pairs.static_xyz, &statics, &static_valid}}) {
        const auto nodes =
            nodes_from_chw(source->data() + std::size_t(i) * plane, pairs.height, pairs.width, beam_stride, col_stride);
        xyz->insert(xyz->end(), nodes.xyz.begin(), nodes.xyz.end());
        valid->insert(valid->end(), nodes.valid.begin(), nodes.valid.end());
      }
    }
  }
  if (frames == 0) fail(dir, "split holds no frames");
  const std::int64_t n = std::int64_t(height) * width;
  auto tensor = [&](std::vector<float>& xyz) {
    return torch::from_blob(xyz.data(), {frames, n, 3}, torch::kFloat32).clone();
  };
  auto mask = [&](std::vector<std::uint8_t>& v) {
    return torch::from_blob(v.data(), {frames, n}, torch::kUInt8).to(torch::kBool);
  };
  PairTensors out;
  out.height = height;
  out.width = width;
  out.dynamic_xyz = tensor(dynamic);
  out.static_xyz = tensor(statics);
  out.input_valid = mask(dynamic_valid);
  out.static_valid = mask(static_valid);
  out.both_valid = out.input_valid & out.static_valid;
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
