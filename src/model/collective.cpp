#include "model/collective.hpp"

#include <algorithm>
#include <cstdint>

#include "core/error.hpp"

namespace glidr::model {

std::string collective_error_line(const std::exception& e) {
  std::string text = e.what();
  if (const auto* c10 = dynamic_cast<const c10::Error*>(&e)) text = c10->what_without_backtrace();
  return text.substr(0, text.find('\n'));
}

namespace {

/// Every rank's rows [m, K] (padded with zeros to the longest part), interleaved into the
/// global batch's order: row p is rank p mod W's row p / W. Backward: the gradient of the whole
/// is summed over the ranks (each holds its own loss's part) and each rank keeps its own rows.
struct GatherRows : public torch::autograd::Function<GatherRows> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& rows,
                               const Collective* group, std::int64_t longest) {
    // The group outlives every graph built with it (the trainer owns it for the whole run).
    ctx->saved_data["group"] = static_cast<std::int64_t>(reinterpret_cast<std::intptr_t>(group));
    ctx->saved_data["rows"] = rows.size(0);
    return group->gather_rows(rows.detach(), longest);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto* group =
        reinterpret_cast<const Collective*>(static_cast<std::intptr_t>(ctx->saved_data["group"].toInt()));
    const std::int64_t rows = ctx->saved_data["rows"].toInt();
    auto whole = grads[0].contiguous().clone();
    group->sum_in_place(whole, "BatchNorm statistics' gradient");
    const int W = group->world_size();
    return {whole.slice(0, group->rank(), whole.size(0), W).slice(0, 0, rows).contiguous(), torch::Tensor(),
            torch::Tensor()};
  }
};

}  // namespace

Collective::Collective(c10::intrusive_ptr<c10d::ProcessGroup> group) : group_(std::move(group)) {}

const std::shared_ptr<const Collective>& Collective::one_process() {
  static const auto alone = std::make_shared<const Collective>();
  return alone;
}

void Collective::wait(const c10::intrusive_ptr<c10d::Work>& work, const char* what) const {
  try {
    work->wait();
  } catch (const std::exception& e) {
    throw Error("rank " + std::to_string(rank()) + " of " + std::to_string(world_size()) + ": lost the group in the " +
                what + " (a rank died, hung or was unreachable): " + collective_error_line(e));
  }
}

void Collective::sum_in_place(torch::Tensor& tensor, const char* what) const {
  if (!distributed()) return;
  std::vector<torch::Tensor> one{tensor};
  c10::intrusive_ptr<c10d::Work> work;
  try {
    work = group_->allreduce(one);
  } catch (const std::exception& e) {
    throw Error("rank " + std::to_string(rank()) + ": the " + std::string(what) +
                " all-reduce failed: " + collective_error_line(e));
  }
  wait(work, what);
}

torch::Tensor Collective::gather_rows(const torch::Tensor& rows, std::int64_t longest) const {
  const std::int64_t K = rows.size(1);
  auto mine = torch::zeros({longest, K}, rows.options());
  mine.slice(0, 0, rows.size(0)).copy_(rows);
  std::vector<std::vector<torch::Tensor>> all(1);
  for (int r = 0; r < world_size(); ++r) all[0].push_back(torch::empty({longest, K}, rows.options()));
  std::vector<torch::Tensor> input{mine};
  wait(group_->allgather(all, input), "BatchNorm statistics");
  return torch::stack(all[0], 1).reshape({longest * world_size(), K});  // [m, W, K]: row p = rank p % W's p / W
}

torch::Tensor Collective::sum_over_scans(const torch::Tensor& per_scan) const {
  auto rows = per_scan;
  if (distributed()) {
    std::vector<torch::Tensor> longest{torch::tensor({per_scan.size(0)}, torch::kInt64)};
    c10d::AllreduceOptions max_options;
    max_options.reduceOp = c10d::ReduceOp::MAX;
    wait(group_->allreduce(longest, max_options), "BatchNorm statistics");
    rows = GatherRows::apply(per_scan, this, longest[0].item<std::int64_t>());  // padding: trailing zero rows
  }
  if (rows.size(0) == 0) return per_scan.sum(0);
  auto total = rows[0];
  for (std::int64_t b = 1; b < rows.size(0); ++b) total = total + rows[b];  // one order for every world size
  return total;
}

std::pair<torch::Tensor, torch::Tensor> Collective::min_max(const torch::Tensor& x, const char* what) const {
  std::vector<torch::Tensor> low{x.clone()}, high{x.clone()};
  if (distributed()) {
    c10d::AllreduceOptions min_options, max_options;
    min_options.reduceOp = c10d::ReduceOp::MIN;
    max_options.reduceOp = c10d::ReduceOp::MAX;
    wait(group_->allreduce(low, min_options), what);
    wait(group_->allreduce(high, max_options), what);
  }
  return {low[0], high[0]};
}

std::vector<std::string> Collective::gather(const std::string& text, const char* what) const {
  if (!distributed()) return {text};
  // Padded to the longest text: a length, then the bytes.
  std::vector<torch::Tensor> length{torch::tensor({std::int64_t(text.size())}, torch::kInt64)};
  c10d::AllreduceOptions max_options;
  max_options.reduceOp = c10d::ReduceOp::MAX;
  wait(group_->allreduce(length, max_options), what);
  const std::int64_t longest = length[0].item<std::int64_t>() + 1;  // and a terminating zero
  auto mine = torch::zeros({longest}, torch::kUInt8);
  std::copy(text.begin(), text.end(), mine.data_ptr<std::uint8_t>());
  std::vector<std::vector<torch::Tensor>> all(1);
  for (int r = 0; r < world_size(); ++r) all[0].push_back(torch::empty({longest}, torch::kUInt8));
  std::vector<torch::Tensor> input{mine};
  wait(group_->allgather(all, input), what);
  std::vector<std::string> out;
  for (const auto& t : all[0]) out.emplace_back(reinterpret_cast<const char*>(t.data_ptr<std::uint8_t>()));
  return out;
}

void Collective::barrier(const char* what) const {
  if (distributed()) wait(group_->barrier(), what);
}

void Collective::sum_gradients(const std::vector<torch::Tensor>& parameters, std::int64_t bucket_bytes) const {
  if (!distributed()) return;
  std::vector<torch::Tensor> grads;
  for (const auto& p : parameters) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  // Buckets in parameter order: one flat tensor each, summed, then copied back.
  for (std::size_t start = 0; start < grads.size();) {
    std::size_t end = start;
    std::int64_t bytes = 0;
    do {
      bytes += grads[end].numel() * std::int64_t(grads[end].element_size());
      ++end;
    } while (end < grads.size() &&
             bytes + grads[end].numel() * std::int64_t(grads[end].element_size()) <= bucket_bytes);
    std::vector<torch::Tensor> flat_parts;
    for (std::size_t i = start; i < end; ++i) flat_parts.push_back(grads[i].reshape({-1}));
    auto bucket = torch::cat(flat_parts);
    sum_in_place(bucket, "gradient all-reduce");
    std::int64_t offset = 0;
    for (std::size_t i = start; i < end; ++i) {
      const auto n = grads[i].numel();
      grads[i].copy_(bucket.slice(0, offset, offset + n).view_as(grads[i]));
      offset += n;
    }
    start = end;
  }
}

}  // namespace glidr::model
