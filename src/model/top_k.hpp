#pragma once
// The running selection of k nearest neighbours that both kNN routes share. No Torch.
#include <cstdint>
#include <cstring>
#include <limits>

namespace glidr::model {

/// The k smallest (score, index) pairs offered so far, ascending; equal scores go to the lower
/// index, so the result does not depend on the order of the offers. Each entry is one 64-bit
/// key, the score's order-preserving bits above the index, so that an insertion compares and
/// moves one word per place. Storage [k] is the caller's. A NaN score ranks after +inf.
class TopK {
 public:
  TopK() = default;
  TopK(std::uint64_t* keys, int k) : keys_(keys), k_(k) {}

  bool full() const { return filled_ == k_; }
  int filled() const { return filled_; }
  /// The k-th score, +inf while fewer than k were offered: a score above it cannot enter.
  float bound() const { return full() ? score_of(keys_[k_ - 1]) : std::numeric_limits<float>::infinity(); }
  std::int32_t index(int rank) const { return std::int32_t(std::uint32_t(keys_[rank])); }

  void offer(float score, std::int32_t index) {
    const std::uint64_t key = (std::uint64_t(ordered_bits(score)) << 32) | std::uint32_t(index);
    if (full() && key >= keys_[k_ - 1]) return;
    int at = full() ? k_ - 1 : filled_++;
    for (; at > 0 && key < keys_[at - 1]; --at) keys_[at] = keys_[at - 1];
    keys_[at] = key;
  }

 private:
  /// Unsigned bits in the order of the floats: negatives reversed below the positives.
  static std::uint32_t ordered_bits(float score) {
    std::uint32_t bits;
    std::memcpy(&bits, &score, sizeof bits);
    return (bits & 0x80000000u) ? ~bits : bits | 0x80000000u;
  }
  static float score_of(std::uint64_t key) {
    const std::uint32_t ordered = std::uint32_t(key >> 32);
    const std::uint32_t bits = (ordered & 0x80000000u) ? ordered & 0x7fffffffu : ~ordered;
    float score;
    std::memcpy(&score, &bits, sizeof score);
    return score;
  }

  std::uint64_t* keys_ = nullptr;
  int k_ = 0, filled_ = 0;
};

}  // namespace glidr::model
