#pragma once
// The metrics as the authors' released evaluation computes them (REFERENCE.md), so that our
// numbers can be set beside the paper's Table 1. They act on whole range images, pixels without a
// return included (as zeros), in the stored units (we pass metres).
//
// Images here are node-major: [H * W, 3] x, y, z, pixel p = row * W + col.
#include <cstdint>
#include <vector>

namespace glidr::metrics {

struct NodeImage {
  const float* xyz = nullptr;  // [height * width, 3]
  int height = 0, width = 0;
  std::int64_t pixels() const { return std::int64_t(height) * width; }
};

/// CD over every pixel's point (zeros included): squared NN distances summed both ways.
double authors_chamfer(const NodeImage& output, const NodeImage& target);

/// Per beam row and channel, P = softmax over the azimuth of the output, Q of the target;
/// 0.5 (KL(P||M) + KL(Q||M)), averaged over rows and channels.
double authors_jsd(const NodeImage& output, const NodeImage& target);

/// 1-D EMD between 40-bin histograms of the pooled coordinate values of the two images (bins over
/// their joint value range): sum over bins of |CDF_P - CDF_Q| * bin width.
double authors_emd(const NodeImage& output, const NodeImage& target, int bins = 40);

/// sqrt of the mean squared error over all 3 H W elements.
double authors_rmse(const NodeImage& output, const NodeImage& target);

/// MMD between a batch of outputs and their targets, each scan one flattened vector, kernel
/// exp(-|x - y|^2): mean K(X, X) + mean K(Y, Y) - 2 mean K(X, Y). Depends on the batch size.
double authors_mmd(const std::vector<NodeImage>& outputs, const std::vector<NodeImage>& targets);

}  // namespace glidr::metrics
