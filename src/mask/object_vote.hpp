#pragma once
// Object-level voting of the mask (not in the paper): the points of one object share one label.
// The per-point test (dynamic_mask.hpp) calls a car's points dynamic only where the sparse
// network's image brackets them well, so it misses parts of cars (the raw scan has four times its
// rows) and scatters false alarms over static structures. Here the non-ground points are grouped
// into objects by voxel connectivity (two points are connected when their voxels of side `voxel`
// touch, faces, edges or corners), and each object with labelled points is dynamic as a whole
// when the majority of them is and its footprint fits a road vehicle (width and length along the
// principal axes of its x-y points, height above its ground; limits from road-vehicle dimensions,
// checked on the real traffic drive's lorry and tanker, not fitted to the labelled frames);
// otherwise it is static as a whole. Real facades, hedges and
// fences that the simulator-trained network does not reproduce are called dynamic over metres;
// they are not shaped like vehicles, and a mover is.
#include <cstdint>
#include <string>
#include <vector>

#include "core/points.hpp"
#include "mask/ground.hpp"

namespace glidr::mask {

/// What decides an object's label: each point's own test (none), the majority of the object's
/// points under the vehicle-shape guard (vote), or the guard alone (shape: every object shaped like
/// a road vehicle is dynamic, whatever the network says; a label-free baseline).
enum class ObjectRule { None, Vote, Shape };

struct ObjectVoteOptions {
  ObjectRule rule = ObjectRule::Vote;
  /// metres: the connectivity of an object's points, for a 64-beam scan (docs/RESULTS.md chooses
  /// it leaving one labelled real frame out at a time); a sparser sensor's rings need more
  float voxel = 0.15f;
  float max_width =
      3.5f;  // metres: road vehicles are at most 2.55 m wide; their mirrors and a lorry seen at an angle need more
  float max_length = 20.0f;  // metres: an articulated bus is 18.75 m
  float max_height = 4.5f;   // metres above the local ground: road vehicles are at most 4 m high
  /// ObjectRule::Shape only, which has no votes to go by: metres above the local ground that an
  /// object's top must reach (a pedestrian or a car is a metre tall or more; kerbs, low bushes
  /// and bollards are not). The vote does without it: its 0.15 m voxels split a far car's rings.
  float shape_min_height = 1.0f;
  /// The ground left out of the objects: each cell's own lowest point (no neighbourhood), so that
  /// a cambered or sloping road, whose points the mask's wider ground test can leave above its
  /// neighbourhood's lowest point, does not join the objects on it into one; a cell whose lowest
  /// point lies a metre under its neighbours' holds a reflection, which would make a lorry over it
  /// too tall for a vehicle.
  GroundOptions ground{2.0f, 0, 0.3f, 1.0f};
};

/// ObjectRule by its name on the command line and in Python: "none", "vote" or "shape"; any other
/// name throws naming it.
ObjectRule object_rule_from_name(const std::string& name);
/// The name of an ObjectRule, as object_rule_from_name reads it.
std::string object_rule_name(ObjectRule rule);
/// ObjectVoteOptions::voxel checked: a finite number of metres in [0.05, 5]; throws naming `what`.
float object_voxel(float metres, const std::string& what);

/// The object of each point: indices into the returned count of objects, in order of first
/// appearance; -1 for the points not in `member` (or not finite). `member` has one flag per point.
std::vector<std::int32_t> object_ids(const Scan& scan, const std::vector<std::uint8_t>& member, float voxel,
                                     std::int32_t& objects);

/// Votes `labels` (kStaticLabel, kDynamicLabel or kUnlabelled per point, dynamic_mask.hpp's
/// encoding) over the objects of the points above options.ground (options.rule Vote or Shape;
/// None leaves them). Unlabelled points stay unlabelled and count for neither side; an object
/// without a vote keeps its labels, a tie is static. `abstain` (one flag per point, or
/// empty): points labelled by another test (the mask's wider ground test calls the lowest part of
/// a car ground, hence static), which take their object's verdict but do not vote.
void vote_objects(const Scan& scan, std::vector<std::uint32_t>& labels, const std::vector<std::uint8_t>& abstain = {},
                  const ObjectVoteOptions& options = {});

}  // namespace glidr::mask
