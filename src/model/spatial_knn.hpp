#pragma once
// Exact k nearest neighbours of a low-dimensional point set (the network's first graph, built in
// x, y, z) with a k-d tree: O(N log N) instead of the all-pairs selection the Gram route needs.
// No Torch.
#include <cstdint>

namespace glidr::model {

/// The largest dimension the k-d tree serves; above it the Gram route is faster.
constexpr int kSpatialKnnMaxDim = 3;

/// For each of the n points [n, dim] (row-major, dim <= kSpatialKnnMaxDim, finite), writes to
/// out [n, k] the k nearest points that are valid (valid == nullptr: all), ordered by (squared
/// distance, index): the distance is the float sum over coordinates of (a_c - b_c)^2, in order,
/// and ties go to the lower index. A point is its own neighbour when it is valid. Where fewer
/// than k points are valid, the rest of the row is the invalid ones in ascending index. k <= n.
/// Rows are computed in parallel (TBB); the result does not depend on the schedule.
void spatial_knn(const float* points, const bool* valid, int n, int dim, int k, std::int32_t* out);

}  // namespace glidr::model
