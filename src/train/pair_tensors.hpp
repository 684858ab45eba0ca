#pragma once
// A split of a paired data set in memory, sparsified to the network's input image.
#include <torch/torch.h>

#include <filesystem>
#include <vector>

#include "topo/persistence_h0.hpp"

namespace glidr::train {

struct PairTensors {
  torch::Tensor dynamic_xyz;   // [F, N, 3] metres, N = height * width, row-major pixels
  torch::Tensor static_xyz;    // [F, N, 3] metres
  torch::Tensor input_valid;   // [F, N] bool: a return in the dynamic scan (the network's nodes)
  torch::Tensor static_valid;  // [F, N] bool: a return in the static scan
  torch::Tensor both_valid;    // [F, N] bool: a return in both scans (the loss's pixels)
  /// The static scans' H0 over both_valid (node indices), for the `matched` topology loss; empty
  /// until compute_target_h0.
  std::vector<topo::H0Result> target_h0;
  int height = 0, width = 0;  // the network's image
  std::int64_t frames() const { return dynamic_xyz.defined() ? dynamic_xyz.size(0) : 0; }
};

/// The folder of a split: DIR/pairs/SPLIT (a simulator output) or DIR/SPLIT.
std::filesystem::path split_dir(const std::filesystem::path& data, const std::string& split);

/// Loads every pair file of the data set at `dir` (layouts of data/pair_dataset.hpp) as the nodes
/// of the network's height x width image (every (H / height)-th row and (W / width)-th column,
/// core/node_image.hpp). At most `max_frames` frames (0: all). Fails when the image does not
/// divide into height x width or the split is empty.
PairTensors load_pairs(const std::filesystem::path& dir, int height, int width, std::int64_t max_frames = 0);

/// Fills data.target_h0 (every frame, in parallel) at the network's scale (metres / `scale`).
void compute_target_h0(PairTensors& data, float scale);

}  // namespace glidr::train
