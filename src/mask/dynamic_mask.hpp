#pragma once
// The static/dynamic mask (paper, Sec. 4: "subtract the dynamic input from the augmented
// output"): ground points are removed first (ground.hpp); every other input point is compared
// with the augmented static scan along its own ray, at the two pixels of the network's (sparse)
// range image that bracket it in azimuth on the nearest row (one, if it lies on a sampled column;
// the azimuth wraps round; if neither
// holds a sample, those of the other row around it). A pixel the network calls empty (no static
// return) is a sample at infinite range. Same elevation, so comparable ranges: the
// point is dynamic when it lies more than `tau` in front of both samples, occluding the static
// scene there as a car in front of a wall does, and (MaskOptions::input_support, where the
// network's input is given) the input is itself dynamic at one of those pixels. Otherwise it is static: on the static
// surface (within tau), or behind it, which a raw point between the sparse image's rows can be and a real obstacle in
// front of the static scene never is. A point with no output point around it, or one the projection drops (non-finite,
// at the origin, outside the field of view), is left unlabelled. Last (MaskOptions::objects), the labels are voted over
// objects (object_vote.hpp).
//
// Encoding of the written .label files: the LiDAR-MOS convention of SemanticKITTI, so existing
// viewers show it: 9 static, 251 moving (dynamic), 0 unlabelled.
#include <cstdint>
#include <string>
#include <vector>

#include "core/node_image.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "mask/ground.hpp"
#include "mask/object_vote.hpp"

namespace glidr::mask {

constexpr std::uint32_t kStaticLabel = 9, kDynamicLabel = 251, kUnlabelled = 0;

struct MaskOptions {
  float tau = 1.0f;  // metres along the ray
  /// Where the static scan carries the network's input: a raw point is dynamic only if the input
  /// is dynamic at one of the pixels it is compared at (its point there more than tau in front of
  /// the output, or the output empty there), so that the network has removed something there.
  /// Without it, a thin or porous structure that the sparse input missed (a pole, a trunk, the
  /// near side of a bush between two sampled columns) lies in front of the scene behind it and
  /// is called dynamic.
  bool input_support = true;
  GroundOptions ground;
  /// Then each object of the scan's non-ground points takes its majority's label (object_vote.hpp).
  ObjectVoteOptions objects;
};

/// MaskOptions::input_support by its name on the command line and in Python: "input" (true) or
/// "none" (false); any other name throws naming it.
bool input_support_from_name(const std::string& name);
/// The name of MaskOptions::input_support: "input" or "none".
std::string input_support_name(bool input_support);

/// The augmented static scan as the network's image: a node image whose `valid` nodes hold a
/// static point, and (optional) the nodes the network says have no static return at all (sky,
/// or beyond range, behind a dynamic object): samples at infinite range, so that an input point
/// there lies in front of the static scene.
struct StaticScan {
  NodeImageView image;
  const std::uint8_t* empty = nullptr;  // [height * width], or null
  NodeImageView input;                  // the network's input, the same size; or none (xyz null)
};

struct DynamicMask {
  std::vector<std::uint32_t> labels;  // one per input point: kStaticLabel, kDynamicLabel or kUnlabelled
  std::size_t ground = 0, dynamic = 0, unlabelled = 0;
};

/// Where each point falls in the network's image, in pixels (pixel (r, c) at (v, u) = (r, c));
/// NaN for points the projection drops.
struct PixelCoordinates {
  std::vector<float> u, v;
};

/// The coordinates of a raw scan's points in the sparsified image of `image` (sensor, size,
/// strides): output pixel (r, c) is full-image pixel (r * beam_stride, c * col_stride). With rows
/// from the point order, `lasers` is the scan's projection's (data::Projection::lasers), or null
/// to find them again.
PixelCoordinates sparse_coordinates(const Scan& scan, const data::ImageOptions& image,
                                    const std::vector<std::int32_t>* lasers = nullptr);

/// The mask of `scan`'s points, located in the output image by `coordinates`.
DynamicMask dynamic_mask(const Scan& scan, const PixelCoordinates& coordinates, const StaticScan& output,
                         const MaskOptions& options = {});

}  // namespace glidr::mask
