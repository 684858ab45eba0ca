#pragma once
// The group of cooperating training processes (ranks) as the layers and the trainer see it: a
// c10d process group (Gloo on CPU), or none for one process. Data parallel with exact semantics:
// each rank holds a part of the global batch, and every sum over the batch (BatchNorm's
// statistics, the loss, the gradients) is a sum over the ranks' parts.
//
// A collective that fails (a rank died, hung past the group's timeout, or the connection broke)
// throws glidr::Error with one line naming this rank and the operation.
#include <torch/torch.h>
#include <torch/csrc/distributed/c10d/ProcessGroup.hpp>

#include <memory>
#include <string>
#include <vector>

namespace glidr::model {

class Collective {
 public:
  /// One process: every operation is the identity.
  Collective() = default;
  explicit Collective(c10::intrusive_ptr<c10d::ProcessGroup> group);
  /// The one-process group, shared (the layers' default).
  static const std::shared_ptr<const Collective>& one_process();

  int rank() const { return group_ ? group_->getRank() : 0; }
  int world_size() const { return group_ ? group_->getSize() : 1; }
  bool distributed() const { return world_size() > 1; }

  /// `tensor` (contiguous) summed over the ranks, in place (every rank gets the same values).
  void sum_in_place(torch::Tensor& tensor, const char* what) const;
  /// The sum over the scans of a global batch of per-scan statistics: `per_scan` [B_r, K] holds
  /// this rank's scans (its positions r, r + W, ... of the batch, train/batches.hpp), and every
  /// rank's rows are added one scan at a time in the batch's order, so that the result has the
  /// same bits for any world size, one process included. Differentiable: with each rank's loss
  /// one part of the group's, the backward pass sums the ranks' gradients (as SyncBatchNorm).
  /// [K]; zeros for a batch without a scan.
  torch::Tensor sum_over_scans(const torch::Tensor& per_scan) const;
  /// Element-wise min and max over the ranks of `x` [K] (double).
  std::pair<torch::Tensor, torch::Tensor> min_max(const torch::Tensor& x, const char* what) const;
  /// Every rank's `text`, by rank.
  std::vector<std::string> gather(const std::string& text, const char* what) const;
  /// Every rank's `rows` [n_r, K], each padded with zero rows to `longest`, interleaved: [W longest, K].
  torch::Tensor gather_rows(const torch::Tensor& rows, std::int64_t longest) const;
  /// Waits until every rank has arrived.
  void barrier(const char* what) const;

  /// The gradients of `parameters` summed over the ranks, in buckets of at most `bucket_bytes`
  /// (each one flat all-reduce). Parameters without a gradient take part as zeros.
  void sum_gradients(const std::vector<torch::Tensor>& parameters, std::int64_t bucket_bytes = 16 << 20) const;

 private:
  void wait(const c10::intrusive_ptr<c10d::Work>& work, const char* what) const;
  c10::intrusive_ptr<c10d::ProcessGroup> group_;
};

/// The first line of a c10d or Gloo exception's text (theirs carry a backtrace).
std::string collective_error_line(const std::exception& e);

}  // namespace glidr::model
