#pragma once
// Object-level voting of the mask (not in the paper): the points of one object share one label.
// The per-point test (dynamic_mask.hpp) calls a car's points dynamic only where the sparse
// network's image brackets them well, so it misses parts of cars (the raw scan has four times its
// rows) and scatters false alarms over static structures. Here the non-ground points are grouped
// into objects by voxel connectivity (two points are connected when their voxels of side `voxel`
// touch, faces, edges or corners), and each object with labelled points takes its majority's
// label, under one guard: an object is made dynamic as a whole only if its footprint fits a road
// vehicle (width and length along the principal axes of its x-y points, height above the local
// ground, limits from road-vehicle dimensions, not fitted to data). A majority-dynamic object of
// another shape (a hedge, a tree, two parked cars touching) keeps its points' own labels.
#include <cstdint>
#include <string>
#include <vector>

#include "core/points.hpp"
#include "mask/ground.hpp"

namespace glidr::mask {

struct ObjectVoteOptions {
  bool vote = true;
  float voxel = 0.4f;        // metres: the connectivity of an object's points
  float max_width = 3.0f;    // metres: road vehicles are at most 2.55 m wide, mirrors and noise aside
  float max_length = 20.0f;  // metres: an articulated bus is 18.75 m
  float max_height = 4.5f;   // metres above the local ground: road vehicles are at most 4 m high
  /// The ground left out of the objects: each cell's own lowest point (no neighbourhood), so that
  /// a cambered or sloping road, whose points the mask's wider ground test can leave above its
  /// neighbourhood's lowest point, does not join the objects on it into one.
  GroundOptions ground{2.0f, 0, 0.3f};
};

/// ObjectVoteOptions::vote by its name on the command line and in Python: "vote" (true) or "none"
/// (false); any other name throws naming it.
bool object_vote_from_name(const std::string& name);

/// The object of each point: indices into the returned count of objects, in order of first
/// appearance; -1 for the points not in `member` (or not finite). `member` has one flag per point.
std::vector<std::int32_t> object_ids(const Scan& scan, const std::vector<std::uint8_t>& member, float voxel, std::int32_t& objects);

/// Votes `labels` (kStaticLabel, kDynamicLabel or kUnlabelled per point, dynamic_mask.hpp's
/// encoding) over the objects of the points above options.ground. Unlabelled points stay
/// unlabelled and count for neither side; a tie stays as it is. `abstain` (one flag per point, or
/// empty): points labelled by another test (the mask's wider ground test calls the lowest part of
/// a car ground, hence static), which take their object's verdict but do not vote.
void vote_objects(const Scan& scan, std::vector<std::uint32_t>& labels, const std::vector<std::uint8_t>& abstain = {},
                  const ObjectVoteOptions& options = {});

}  // namespace glidr::mask
