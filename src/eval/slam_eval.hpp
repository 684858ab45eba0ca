#pragma once
// Does augmentation help navigation? (paper, Sec. 5.3, Tables 3-4.) For each simulated sequence,
// KISS-ICP-class odometry (odometry/pipeline.hpp) on
//   dense-static   the dense static twin (the upper bound);
//   dynamic        the original dynamic scans, sparsified to the network's input;
//   segmented-out  the same sparse scans with the movable classes removed by the labels;
//   moving-out     the same sparse scans with only the moving-* classes removed (parked cars kept):
//                  what a perfect mask of the moving objects alone would give;
//   NAME/INPUT     each model's augmented frames as each SLAM input (augment/slam_points.hpp):
//                  output (the network's points), masked, hybrid;
// each scored against the ground-truth poses: ATE, RPE (delta 1 frame), KITTI segment errors, and
// the rigidity of its frames (odometry/rigidity.hpp).
// By default every method's scans lose their ground first (mask/ground.hpp): the simulator's
// ground rings pull point-to-point ICP towards zero motion (see slam_eval.cpp). Since its roads
// undulate the dense static scans register as well with their ground as without it,
// but the sparse 16 x 128 scans still lock onto it, which real sparse scans do not.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "augment/slam_points.hpp"
#include "eval/evaluate.hpp"
#include "odometry/pipeline.hpp"
#include "odometry/trajectory_metrics.hpp"

namespace glidr::eval {

struct SlamEvalOptions {
  std::filesystem::path root;          // a simulator output: sequences/XX/{velodyne,labels,static/velodyne,poses.txt}
  std::vector<std::string> sequences;  // XX
  std::vector<ModelSpec> models;
  std::size_t max_frames = 0;  // 0: all
  odometry::OdometryOptions odometry;
  int threads = 0;
  std::filesystem::path png_dir;  // one trajectory picture per sequence when not empty
  bool remove_ground = true;      // every method's scans without their ground
  std::vector<augment::SlamPoints> slam_points = {augment::SlamPoints::Output, augment::SlamPoints::Masked,
                                                  augment::SlamPoints::Hybrid};
};

struct SlamScore {
  odometry::TrajectoryScore trajectory;
  double rigidity_m = 0;             // of the points given to the odometry, under the true motion
  std::size_t empty_frames = 0;      // of all frames given: none left to register (OdometryPipeline::empty_frames)
  std::size_t overruled_frames = 0;  // the guarded input's frames registered by their masked points
};

/// The augmentation models of a SLAM comparison (shared by the simulated and the real one).
class SlamModels {
 public:
  /// Each checkpoint read for `sensor`'s raw scans, inferring with `threads` threads.
  SlamModels(const std::vector<ModelSpec>& specs, int threads, const std::string& sensor);
  /// What every sparse method sees: the first model's input image (16 x 128 without models).
  const data::ImageOptions& sparse() const { return sparse_; }
  /// What one SLAM input gives the odometry for a frame: its points; for the guarded input every
  /// input point and the masked ones beside them, for the confirmed input the dynamic ones and the
  /// masked ones.
  struct Frame {
    Scan points, static_points;
    augment::SlamPoints input = augment::SlamPoints::Output;
    /// Registers the frame with `odometry` as its input asks (points already in the odometry's form).
    void register_with(odometry::OdometryPipeline& odometry, const Points3d& points,
                       const Points3d& static_points) const;
    /// Every point the frame gives the odometry.
    Scan all_points() const;
  };
  /// Each model's augmented `scan` as each of `inputs`: model-major, as model_input_names().
  std::vector<Frame> slam_inputs(const Scan& scan, const std::vector<augment::SlamPoints>& inputs);

 private:
  std::vector<std::unique_ptr<augment::Augmenter>> models_;
  data::ImageOptions sparse_;
};

/// NAME/INPUT for each model x SLAM input, model-major (the order of SlamModels::slam_inputs).
std::vector<std::string> model_input_names(const std::vector<ModelSpec>& models,
                                           const std::vector<augment::SlamPoints>& inputs);

/// sequence -> method -> score; methods in the order of slam_methods().
using SlamResult = std::map<std::string, std::map<std::string, SlamScore>>;

std::vector<std::string> slam_methods(const SlamEvalOptions& options);

/// Progress on stderr; one-line errors for a missing sequence, labels or poses, or a checkpoint.
SlamResult slam_evaluate(const SlamEvalOptions& options);

/// One bird's-eye picture of `methods`' aligned trajectories over the reference (`truth`, named
/// `reference` in the legend), under `title` (folders made).
void write_trajectories_png(const std::filesystem::path& png, const std::string& title,
                            const std::map<std::string, SlamScore>& scores, const std::vector<std::string>& methods,
                            const odometry::Trajectory& truth, const std::string& reference = "ground truth");

nlohmann::json to_json(const SlamResult& result);
/// The paper's two tables, ATE and RPE (translation / rotation), then KITTI drift and rigidity: a
/// row per method (in the order given), a column per sequence; and a line naming each method's
/// empty frames, where it had any.
std::string to_markdown(const SlamResult& result, const std::vector<std::string>& methods);

}  // namespace glidr::eval
