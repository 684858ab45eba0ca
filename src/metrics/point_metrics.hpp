#pragma once
// Point-set metrics in the definitions of the paper's supplementary (Sec. "LiDAR Reconstruction
// Evaluation Metrics"). Units are those of the points (we pass metres).
#include "core/points.hpp"

namespace glidr::metrics {

/// CD = sum_{x in A} min_{y in B} |x - y|^2 + sum_{y in B} min_{x in A} |x - y|^2 (exact, brute
/// force, threaded). 0 when either set is empty and the other is too; +inf when only one is.
double chamfer(const Points3f& a, const Points3f& b);

/// RMSE over corresponding points: sqrt(mean_i |a_i - b_i|^2). Sizes must agree.
double rmse(const Points3f& a, const Points3f& b);

/// MMD with a Gaussian kernel k(x, y) = exp(-|x - y|^2 / (2 sigma^2)): the distance between the
/// two kernel mean embeddings, sqrt(mean k(A, A) + mean k(B, B) - 2 mean k(A, B)).
double mmd_gaussian(const Points3f& a, const Points3f& b, double sigma);

/// JSD(P || Q) = (KL(P || M) + KL(Q || M)) / 2, M = (P + Q) / 2, in nats (at most ln 2), of the
/// empirical distributions of the two sets over a grid of cubic cells of side `cell`.
double jsd_voxel(const Points3f& a, const Points3f& b, double cell);

}  // namespace glidr::metrics
