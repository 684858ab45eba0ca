#pragma once
// Static clutter: a training-time augmentation that puts synthetic static structures (poles and
// porous bushes) in front of a training frame's static surfaces, in its input and its target
// alike. The simulator's towns are short of the thin and porous structures that real streets are
// full of, and the mask's false alarms on real frames are where the network removed one
// (docs/RESULTS.md, "Masks on real KITTI frames"); a structure that is in the input and in the
// target teaches the network to keep it. Not in the paper.
//
// A structure stands at a horizontal distance d from the sensor across a few adjacent columns and
// covers each ray of those columns whose height at d lies between its bottom and top (sensor frame,
// z up, metres): a ray is replaced by its hit on the structure where that hit is in front of what
// the ray saw, by more than kClutterMargin in input and target. Only static pixels take part:
// a return in both scans at the same range (within kSameSurface), so the input's moving objects and
// the no-return pixels stay as they were.
#include <torch/torch.h>

#include <cstdint>

namespace glidr::train {

inline constexpr double kClutterMargin = 0.5;  // metres in front of the surface behind
inline constexpr double kSameSurface = 0.05;   // metres: input and target see one surface

/// `per_frame` structures per frame on average (Poisson), a share `poles` of them poles (one column, 2.5-30 m
/// away, from below the ground to 0-3.5 m above the sensor, range noise 3 cm), the others bushes
/// (1-4 columns, 2.5-20 m, 0.6-3 m tall from 1.8 m below to 0.5 m above the sensor, each ray hit
/// with a probability of 0.4-0.9 at up to 0.8 m behind the front). Each frame's structures are
/// drawn from (seed, epoch, frame) alone: the same in any batch, on any rank, after a resume.
struct ClutterOptions {
  double per_frame = 0;  // 0: none
  std::uint64_t seed = 0;
  double poles = 0.5;  // the share of poles, in [0, 1]
};

/// Adds the clutter of `epoch` to frames `frames` [B] (int64: their indices in the training set)
/// whose input and target points are `input` and `target` [B, N, 3] (float, metres / `scale`,
/// N = height * width, row-major pixels), in place; `input_valid` and `target_valid` [B, N] bool
/// say which pixels have a return, and stay as they are (a structure only moves returns closer).
/// Returns how many rays were replaced (a ray that two structures cover counts twice).
std::int64_t add_static_clutter(torch::Tensor& input, torch::Tensor& target, const torch::Tensor& input_valid,
                                const torch::Tensor& target_valid, const torch::Tensor& frames, int epoch, float scale,
                                int height, int width, const ClutterOptions& options);

}  // namespace glidr::train
