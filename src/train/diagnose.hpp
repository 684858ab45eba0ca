#pragma once
// Diagnostics of a trained generator (`glidr diagnose`): what its BatchNorm layers learnt (the
// norms of each layer's scale and shift), how much of its embedding spaces it uses (effective
// rank), and its validation L1 with the running statistics it was saved with and after they are
// recomputed over training frames (a lag of the momentum average behind the weights shows as a
// difference); and whether its outputs follow their scans at all: how much they vary from scan to
// scan against the targets, its L1 against the mean training scan's and the identity's, and what
// its return head calls (a network that gives every scan nearly the same output has collapsed).
#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace glidr::train {

struct DiagnoseOptions {
  std::filesystem::path checkpoint;
  std::filesystem::path data;             // empty: the data set the model was trained on
  std::int64_t val_frames = 150;          // validation frames for L1 (0: all)
  std::int64_t calibration_frames = 256;  // training frames for the BatchNorm recalibration
  std::int64_t rank_frames = 16;          // validation frames whose nodes give the effective ranks
  int threads = 0;
};

struct BatchNormStats {
  std::string layer;  // module path, e.g. edgeconv2 or decoder.1
  int channels = 0;
  double scale_norm = 0, shift_norm = 0;  // L2 norms of gamma and beta
};

struct EmbeddingStats {
  std::string name;  // embedding_64, embedding_128, embedding_512
  int channels = 0;
  std::int64_t nodes = 0;
  /// exp of the entropy of the normalised singular values of the centred node features (Roy and
  /// Vetterli, 2007): 1 for features on a line, `channels` for isotropic ones.
  double effective_rank = 0;
  double rms_spread = 0;  // RMS distance of a node's features from their mean
};

/// The outputs on the validation frames against what a collapsed network would give.
struct OutputStats {
  /// node_spread of the outputs and of the targets over the nodes with a return in input and
  /// target (metres); their ratio is 0 for a network that gives every scan the same output.
  double output_spread = 0, target_spread = 0;
  double mean_scan_l1 = 0;  // validation L1 of the mean training scan (each node's mean static point), to every frame
  double identity_l1 = 0;   // validation L1 of returning the input
  /// With a return head (else -1): the share of the input nodes where the static target has no
  /// return that it calls a return, and of those where it has one that it calls empty.
  double false_returns = -1, missed_returns = -1;
};

struct Diagnosis {
  std::vector<BatchNormStats> batchnorm;
  std::vector<EmbeddingStats> embeddings;
  OutputStats outputs;
  double val_l1 = 0, val_l1_calibrated = 0;
  std::int64_t val_frames = 0, calibration_frames = 0;
};

/// Fails with one line naming the checkpoint or the data.
Diagnosis diagnose(const DiagnoseOptions& options);

nlohmann::json to_json(const Diagnosis& diagnosis);

/// How much points `xyz` [B, N, 3] vary from scan to scan: for each node with `valid` [B, N] in two
/// scans or more, the RMS distance of its points from their mean; the mean over those nodes (0
/// when there is none).
double node_spread(const torch::Tensor& xyz, const torch::Tensor& valid);

/// exp(entropy of sigma / sum sigma) of the singular values of `features` [M, C] after centring.
double effective_rank(const std::vector<float>& features, std::int64_t rows, std::int64_t channels);

}  // namespace glidr::train
