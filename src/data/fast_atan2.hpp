#pragma once
// A float atan2 for the hot loops of the projection and the scan unfolding (internal to glidr_data).
#include <cmath>
#include <limits>

namespace glidr::data {

/// atan2 in float without branches, so the projection loop vectorises: reduce to t in [0, 1],
/// atan(t) = t P(t^2) with P of degree 8 fitted by least squares on Chebyshev nodes
/// (max error 6e-9 rad in exact arithmetic, below float rounding), then undo the reduction.
inline float fast_atan2(float y, float x) {
  constexpr float kPiF = 3.14159265358979f;
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
  const float t = lo / (hi > std::numeric_limits<float>::min() ? hi : std::numeric_limits<float>::min());
  const float t2 = t * t;
  float p = 0.0024697512443172098f;
  p = p * t2 - 0.014465116948308326f;
  p = p * t2 + 0.039910840797170145f;
  p = p * t2 - 0.07249002396514995f;
  p = p * t2 + 0.1050787796939421f;
  p = p * t2 - 0.14164501169425708f;
  p = p * t2 + 0.19986564127040335f;
  p = p * t2 - 0.3333265972872635f;
  p = p * t2 + 0.9999999059146689f;
  float a = t * p;
  a = ay > ax ? 0.5f * kPiF - a : a;
  a = x < 0.f ? kPiF - a : a;
  return y < 0.f ? -a : a;
}

}  // namespace glidr::data
