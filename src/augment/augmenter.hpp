#pragma once
// GLiDR at inference: a raw scan (or a range image) in, the augmented static scan and the
// static/dynamic mask of the input points out. Torch stays behind the implementation.
//
// Pixels without a return in the network's input are not trusted in the output (the loss never
// sees them, model/loss.hpp): the augmented scan holds the output points of the input's valid
// pixels, in which the dynamic objects have been replaced by the static scene behind them.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/node_image.hpp"
#include "data/kitti.hpp"
#include "data/projection.hpp"
#include "mask/dynamic_mask.hpp"

namespace glidr::augment {

struct AugmentOptions {
  /// How a raw scan becomes the network's input: by default KITTI's raw scans with their rows from
  /// the points' order (hdl64-rings, data/projection.hpp), as the simulator's beams are its rows.
  /// Strides left at 1 are derived from the model: full size / model size (the paper's 8 and 4 for
  /// a 16 x 128 model on 64 x 1024).
  data::ImageOptions image{data::sensor_profile("hdl64-rings")};
  mask::MaskOptions mask;
  int threads = 0;  // 0: all cores
};

/// The network's outputs for node images.
struct Inference {
  std::vector<float> xyz;  // [batch, N, 3] metres
  /// [batch, N]: input returns where the model's return head says the static scene has none
  /// (always 0 for a model without one).
  std::vector<std::uint8_t> empty;
};

struct Augmented {
  NodeImage input;                         // the network's input image (its sparse nodes), metres
  NodeImage output;                        // the augmented static scan as nodes: valid where it holds a point
  std::vector<std::uint8_t> empty;         // [nodes]: input returns the network says have no static return
  std::vector<float> input_intensity;      // [nodes]: the input's reflectance
  std::vector<std::uint32_t> node_labels;  // [nodes]: the mask of each input node at its own pixel
  Scan points;                             // the augmented static scan (the input's intensity)
  mask::DynamicMask mask;                  // one label per input point
  data::ProjectionStats stats;             // of the raw scan's projection
  /// Why a raw scan's rows are by elevation although the sensor's come from the point order (the
  /// refusal of its order: a partial scan); empty otherwise.
  std::string by_elevation;
  double infer_ms = 0;
};

/// What raw_scan does with a scan whose point order does not give its lasers.
enum class RowFallback {
  Refuse,       // throw the data::ScanOrderError (a lone scan: the user asked for it by laser)
  ByElevation,  // project it by elevation and say why in Augmented::by_elevation (a frame of a run)
};

class Augmenter {
 public:
  /// Loads the model (a checkpoint, or an ensemble manifest: augment/ensemble.hpp); fails with one
  /// line naming the file, or when `options.image` does not sparsify to the model's input size.
  Augmenter(const std::filesystem::path& checkpoint, AugmentOptions options);
  ~Augmenter();
  Augmenter(const Augmenter&) = delete;
  Augmenter& operator=(const Augmenter&) = delete;

  /// A raw scan: projected and sparsified per the options; the mask covers every input point.
  Augmented raw_scan(const Scan& scan, RowFallback fallback = RowFallback::Refuse);
  /// A range image at any size that divides into the model's: sparsified by the quotient; the
  /// mask covers the sparse image's points, in pixel order.
  Augmented range_image(const data::RangeImage& image);
  /// The network alone: node images [batch, N, 3] metres with their returns [batch, N].
  Inference infer(const std::vector<float>& xyz, const std::vector<std::uint8_t>& valid, int batch);

  int height() const;
  int width() const;
  const data::ImageOptions& image_options() const { return options_.image; }

 private:
  Augmented finish(const data::RangeImage& sparse, const Scan& points, const mask::PixelCoordinates& where);

  struct Model;
  std::unique_ptr<Model> model_;
  AugmentOptions options_;
};

}  // namespace glidr::augment
