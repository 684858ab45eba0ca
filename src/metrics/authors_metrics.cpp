#include "metrics/authors_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "metrics/point_metrics.hpp"

namespace glidr::metrics {
namespace {

void check_same_shape(const NodeImageView& a, const NodeImageView& b) {
  if (a.height != b.height || a.width != b.width) {
    throw Error("metrics: output image " + std::to_string(a.height) + " x " + std::to_string(a.width) + " and target " +
                std::to_string(b.height) + " x " + std::to_string(b.width) + " differ");
  }
}

Points3f all_points(const NodeImageView& image) {
  Points3f points(std::size_t(image.nodes()));
  for (std::int64_t p = 0; p < image.nodes(); ++p) points[std::size_t(p)] = Eigen::Vector3f(image.xyz + 3 * p);
  return points;
}

double squared_distance(const NodeImageView& a, const NodeImageView& b) {
  double sum = 0;
  for (std::int64_t e = 0; e < 3 * a.nodes(); ++e) {
    const double d = double(a.xyz[e]) - double(b.xyz[e]);
    sum += d * d;
  }
  return sum;
}

}  // namespace

double authors_chamfer(const NodeImageView& output, const NodeImageView& target) {
  check_same_shape(output, target);
  return chamfer(all_points(output), all_points(target));
}

double authors_jsd(const NodeImageView& output, const NodeImageView& target) {
  check_same_shape(output, target);
  const int W = output.width;
  std::vector<double> p(static_cast<std::size_t>(W)), q(static_cast<std::size_t>(W));
  auto softmax = [W](const NodeImageView& image, int row, int channel, std::vector<double>& out) {
    double top = -1e300;
    for (int w = 0; w < W; ++w) top = std::max(top, double(image.xyz[3 * (std::int64_t(row) * W + w) + channel]));
    double sum = 0;
    for (int w = 0; w < W; ++w)
      sum += out[std::size_t(w)] = std::exp(double(image.xyz[3 * (std::int64_t(row) * W + w) + channel]) - top);
    for (auto& v : out) v /= sum;
  };
  double total = 0;
  for (int row = 0; row < output.height; ++row) {
    for (int channel = 0; channel < 3; ++channel) {
      softmax(output, row, channel, p);
      softmax(target, row, channel, q);
      double kl_p = 0, kl_q = 0;
      for (int w = 0; w < W; ++w) {
        const double pw = p[std::size_t(w)], qw = q[std::size_t(w)], m = 0.5 * (pw + qw);
        if (pw > 0) kl_p += pw * std::log(pw / m);
        if (qw > 0) kl_q += qw * std::log(qw / m);
      }
      total += 0.5 * (kl_p + kl_q);
    }
  }
  return total / (3.0 * output.height);
}

double authors_emd(const NodeImageView& output, const NodeImageView& target, int bins) {
  check_same_shape(output, target);
  const std::int64_t n = 3 * output.nodes();
  if (n == 0) return 0;
  float lo = output.xyz[0], hi = output.xyz[0];
  for (std::int64_t e = 0; e < n; ++e) {
    lo = std::min({lo, output.xyz[e], target.xyz[e]});
    hi = std::max({hi, output.xyz[e], target.xyz[e]});
  }
  if (!(hi > lo)) return 0;
  const double width = (double(hi) - double(lo)) / bins;
  std::vector<double> hp(std::size_t(bins), 0.0), hq(std::size_t(bins), 0.0);
  auto bin_of = [&](float v) { return std::min(bins - 1, int((double(v) - lo) / width)); };
  for (std::int64_t e = 0; e < n; ++e) {
    hp[std::size_t(bin_of(output.xyz[e]))] += 1.0 / double(n);
    hq[std::size_t(bin_of(target.xyz[e]))] += 1.0 / double(n);
  }
  double cdf_gap = 0, emd = 0;
  for (int k = 0; k < bins; ++k) {
    cdf_gap += hp[std::size_t(k)] - hq[std::size_t(k)];
    emd += std::abs(cdf_gap) * width;
  }
  return emd;
}

double authors_rmse(const NodeImageView& output, const NodeImageView& target) {
  check_same_shape(output, target);
  if (output.nodes() == 0) return 0;
  return std::sqrt(squared_distance(output, target) / double(3 * output.nodes()));
}

double authors_mmd(const std::vector<NodeImageView>& outputs, const std::vector<NodeImageView>& targets) {
  if (outputs.size() != targets.size() || outputs.empty()) throw Error("metrics: MMD needs equal, non-empty batches");
  auto mean_kernel = [](const std::vector<NodeImageView>& x, const std::vector<NodeImageView>& y) {
    double sum = 0;
    for (const auto& a : x) {
      for (const auto& b : y) {
        check_same_shape(a, b);
        sum += std::exp(-squared_distance(a, b));
      }
    }
    return sum / double(x.size() * y.size());
  };
  return mean_kernel(outputs, outputs) + mean_kernel(targets, targets) - 2 * mean_kernel(outputs, targets);
}

}  // namespace glidr::metrics
