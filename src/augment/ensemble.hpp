#pragma once
// Ensembles of train seeds, meant to take the train seed's share out of a model's figures (on
// the real KITTI frames a seed alone moves the mask's IoU by several hundredths: docs/RESULTS.md).
//
// A model path names a checkpoint, or a manifest: a `.json` file
//   {"ensemble": ["seed0.pt", "seed1.pt", "seed2.pt"]}
// whose members (paths relative to the manifest's folder, or absolute) are checkpoints of one
// image size. Whatever runs the network through Augmenter takes either: augment, eval, slam-eval
// and the Python module (not diagnose, which reads one network's BatchNorm statistics).
#include <filesystem>
#include <vector>

#include "augment/augmenter.hpp"

namespace glidr::augment {

/// A manifest holds at most this many members.
inline constexpr int kMaxEnsembleMembers = 16;

/// Whether `model` names a manifest (by its `.json` extension) rather than a checkpoint.
bool is_ensemble_manifest(const std::filesystem::path& model);

/// The checkpoints a model path stands for: the path itself, or a manifest's members, each an
/// existing file. Fails with one line naming the manifest: unreadable or not JSON, no
/// "ensemble" list of 1 to kMaxEnsembleMembers paths, a member missing or itself a manifest.
std::vector<std::filesystem::path> ensemble_members(const std::filesystem::path& model);

/// The members' inferences for the same images, combined node by node: the output of the member
/// whose output range is the median (the lower one for an even count; equal ranges ordered by
/// member), an output the return head calls empty counting as infinitely far, so that the
/// combination is empty where most members are. For an odd count, an input point is then more
/// than tau in front of the combined output exactly where it is in front of most members'
/// outputs: the per-pixel test of the mask (mask/dynamic_mask.hpp) becomes the members' majority
/// vote (a raw point's label also takes the pixels beside it, the input's support and the object
/// voting, so it is not the members' majority label). A mean would not do: the mean of a removed
/// car (the wall behind it) and a kept one is a surface that is neither. The geometry follows the
/// same ranking, so a member whose return head wrongly says "empty" moves the pick to a farther
/// output, and where most members say "empty" the points are one of theirs (which `glidr eval`,
/// reading every node's point, measures as it does a single model's).
/// All members hold the same number of nodes; one member is returned as it is.
Inference median_of_members(std::vector<Inference> members);

}  // namespace glidr::augment
