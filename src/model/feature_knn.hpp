#pragma once
// Exact k nearest neighbours in a feature space of any width (the network's graphs after the
// first, built on 64-256 channels): Gram tiles between the leaves of a bisection tree, each leaf
// visiting the others nearest first, and skipping a leaf for a row when the triangle inequality
// puts all of it beyond the row's k-th distance so far. The features of a scan are smooth over
// space, so most leaves are skipped for most rows. No Torch.
#include <cstdint>

namespace glidr::model {

/// Work counters: how much of the all-pairs Gram matrix a call computed.
struct FeatureKnnStats {
  std::int64_t gram_entries = 0;  // products g_i . g_j computed (n^2 for all pairs)
};

/// For each of the n points [n, dim] (row-major, finite), writes to out [n, k] the k nearest
/// valid points (valid == nullptr: all), nearest first. The squared distance is computed as
/// |g_j|^2 - 2 g_i . g_j on the features centred on their valid mean (float: near ties at the
/// k-th place may fall either way), and equal scores go to the lower index. A point is its own
/// neighbour when it is valid. Where fewer than k points are valid, the rest of the row is the
/// invalid ones in ascending index. 1 <= k <= n. Leaves are computed in parallel (TBB); the
/// result does not depend on the schedule.
void feature_knn(const float* points, const bool* valid, int n, int dim, int k, std::int32_t* out,
                 FeatureKnnStats* stats = nullptr);

}  // namespace glidr::model
