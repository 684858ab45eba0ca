#pragma once
// The metrics as the authors' released evaluation computes them (prashkmr/GLiDR), so that our
// numbers can be set beside the paper's Table 1. They act on whole range images, pixels without a
// return included (as zeros), in the stored units (we pass metres).
//
// Images here are node images (core/node_image.hpp): [H * W, 3] x, y, z, node p = row * W + col;
// their `valid` is not read (pixels without a return count as zeros).
#include <cstdint>
#include <vector>

#include "core/node_image.hpp"

namespace glidr::metrics {

/// CD over every pixel's point (zeros included): squared NN distances summed both ways.
double authors_chamfer(const NodeImageView& output, const NodeImageView& target);

/// Per beam row and channel, P = softmax over the azimuth of the output, Q of the target;
/// 0.5 (KL(P||M) + KL(Q||M)), averaged over rows and channels.
double authors_jsd(const NodeImageView& output, const NodeImageView& target);

/// 1-D EMD between 40-bin histograms of the pooled coordinate values of the two images (bins over
/// their joint value range): sum over bins of |CDF_P - CDF_Q| * bin width.
double authors_emd(const NodeImageView& output, const NodeImageView& target, int bins = 40);

/// sqrt of the mean squared error over all 3 H W elements.
double authors_rmse(const NodeImageView& output, const NodeImageView& target);

/// MMD between a batch of outputs and their targets, each scan one flattened vector, kernel
/// exp(-|x - y|^2): mean K(X, X) + mean K(Y, Y) - 2 mean K(X, Y). Depends on the batch size.
double authors_mmd(const std::vector<NodeImageView>& outputs, const std::vector<NodeImageView>& targets);

}  // namespace glidr::metrics
