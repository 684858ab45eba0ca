#include "augment/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pair_dataset.hpp"
#include "data/pcd.hpp"
#include "data/ply.hpp"
#include "data/png.hpp"
#include "data/sequence.hpp"
#include "mask/mask_picture.hpp"
#include "ros_io/bag.hpp"

namespace glidr::augment {
namespace {

namespace fs = std::filesystem;
using ros_io::StampedScan;

double since_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// One frame of a run over raw scans: from a sequence folder, a lone scan or a bag.
struct Frame {
  std::string name;  // the frame in messages: the file, or "BAG message I"
  std::string stem;  // its outputs' file name: the scan's stem, or the message index
  StampedScan scan;
  std::filesystem::path labels;  // its .label file, or empty
};

/// The frames of `options.in` in order, read one at a time.
class Frames {
 public:
  explicit Frames(const RunOptions& options) : options_(options) {
    std::error_code ec;
    if (ros_io::is_bag(options.in)) {
      bag_.emplace(options.in, options.topic);
      count_ = bag_->size();
    } else if (fs::is_directory(options.in, ec)) {
      const auto seq = data::open_sequence(options.in);
      scans_ = seq.scans;
      labels_ = seq.labels;
      extras_ = {seq.poses, seq.calib, seq.times};
      if (!seq.times.empty()) times_ = data::read_times(seq.times);
      times_path_ = seq.times;
      if (!times_.empty() && times_.size() != scans_.size()) {
        fail(seq.times, std::to_string(times_.size()) + " times for " + std::to_string(scans_.size()) + " scans");
      }
      count_ = scans_.size();
    } else {
      scans_ = {options.in};
      if (const auto sibling = data::sibling_labels(options.in); !sibling.empty()) labels_ = {sibling};
      count_ = 1;
    }
    if (options.max_frames > 0) count_ = std::min(count_, options.max_frames);
  }

  std::size_t size() const { return count_; }
  /// A lone scan is refused when its lasers cannot be found; a frame of a run is projected by
  /// elevation instead, with a warning.
  bool lone_scan() const { return !bag_ && scans_.size() == 1 && scans_.front() == options_.in; }
  /// The sequence's poses, calib and times, to copy beside the outputs (a folder's only).
  const std::vector<fs::path>& extras() const { return extras_; }

  bool next(Frame& frame) {
    if (index_ >= count_) return false;
    char stem[32];
    std::snprintf(stem, sizeof stem, "%06zu", index_);
    if (bag_) {
      if (!bag_->next(frame.scan)) fail(options_.in, "ends before its message " + std::to_string(index_));
      frame.name = options_.in.string() + " message " + std::to_string(index_);
      frame.stem = stem;
      frame.labels.clear();
    } else {
      frame.name = scans_[index_].string();
      frame.stem = scans_[index_].stem().string();
      frame.scan.points = data::read_scan(scans_[index_]);
      // KITTI's 10 Hz where there is no times.txt
      frame.scan.stamp_ns = times_.empty() ? std::int64_t(index_) * 100000000
                                           : naming(times_path_, [&] { return ros_io::stamp_ns(times_[index_]); });
      frame.scan.frame_id = ros_io::kDefaultFrame;
      frame.labels = labels_.empty() ? fs::path() : labels_[index_];
    }
    ++index_;
    return true;
  }

 private:
  const RunOptions& options_;
  std::optional<ros_io::BagReader> bag_;
  std::vector<fs::path> scans_, labels_, extras_;
  std::vector<double> times_;
  fs::path times_path_;
  std::size_t count_ = 0, index_ = 0;
};

/// The first `lines` lines of `text`.
std::string first_lines(const std::string& text, std::size_t lines) {
  std::size_t at = 0;
  for (std::size_t n = 0; n < lines && at < text.size(); ++n) {
    const std::size_t end = text.find('\n', at);
    at = end == std::string::npos ? text.size() : end + 1;
  }
  return text.substr(0, at);
}

/// Where a run's frames go: an output folder (velodyne/*.bin, labels/*.label and, on request,
/// ply/, npy/ and png/) or a bag (/glidr/static and /glidr/mask, a message each per frame).
class Outputs {
 public:
  Outputs(const RunOptions& options, const Frames& frames) : options_(options) {
    if (ros_io::is_bag(options.out)) {
      bag_.emplace(options.out);
      return;
    }
    // calib.txt as it is; poses.txt and times.txt (a line a scan) cut to the frames augmented.
    for (const auto& extra : frames.extras()) {
      if (extra.empty()) continue;
      std::string text = read_file(extra);
      if (extra.filename() != "calib.txt") text = first_lines(text, frames.size());
      write_text_atomically(options.out / extra.filename(), text);
    }
  }

  void write(const Frame& frame, const Augmented& a) {
    const Scan points = slam_points(a, options_.slam_points);
    if (bag_) {
      bag_->write(kStaticTopic, {frame.scan.stamp_ns, frame.scan.frame_id, points});
      bag_->write(kMaskTopic, frame.scan, &a.mask.labels);
      return;
    }
    const fs::path& out = options_.out;
    std::vector<std::string> dirs = {"velodyne", "labels"};
    if (options_.ply) dirs.push_back("ply");
    if (options_.npy) dirs.push_back("npy");
    if (options_.png) dirs.push_back("png");
    for (const auto& dir : dirs) fs::create_directories(out / dir);
    data::write_bin(out / "velodyne" / (frame.stem + ".bin"), points);
    data::write_labels(out / "labels" / (frame.stem + ".label"), a.mask.labels);
    if (options_.ply) data::write_ply(out / "ply" / (frame.stem + ".ply"), points);
    if (options_.npy) {
      data::write_npy(out / "npy" / (frame.stem + ".npy"),
                      {3, std::size_t(a.output.height), std::size_t(a.output.width)}, to_chw(a.output));
    }
    if (options_.png)
      data::write_png(out / "png" / (frame.stem + ".png"),
                      mask::augmentation_picture(frame.scan.points, a.points, a.mask.labels));
    if (ros_io::is_bag(options_.in)) stamps_.push_back(frame.scan.stamp_ns);
  }

  /// A bag is put in place; a folder made from a bag gets the messages' stamps as times.txt, and
  /// every folder its augment.json: the input and what velodyne/ holds, which `glidr view` reads.
  /// The input is relative to the folder where it sits beside the folder or in it (so that the two
  /// move together), else absolute.
  void finish() {
    if (bag_) {
      bag_->commit();
      return;
    }
    if (!stamps_.empty()) ros_io::write_stamps(options_.out / "times.txt", stamps_);
    const fs::path in = fs::absolute(options_.in);
    const fs::path relative = in.lexically_normal().lexically_relative(fs::absolute(options_.out).lexically_normal());
    const bool near = !relative.empty() && relative.string().rfind("../..", 0) != 0;
    const nlohmann::json manifest = {{"in", (near ? relative : in).string()},
                                     {"slam_points", slam_points_name(options_.slam_points)}};
    write_text_atomically(options_.out / "augment.json", manifest.dump(2) + "\n");
  }

 private:
  const RunOptions& options_;
  std::optional<ros_io::BagWriter> bag_;
  std::vector<std::int64_t> stamps_;
};

void count(RunTotals& totals, const Scan& input, const Augmented& a, double frame_ms,
           const std::vector<std::uint32_t>* labels) {
  ++totals.frames;
  totals.points_in += input.size();
  totals.points_out += a.points.size();
  totals.dynamic += a.mask.dynamic;
  totals.ground += a.mask.ground;
  totals.unlabelled += a.mask.unlabelled;
  totals.infer_ms += a.infer_ms;
  totals.frame_ms += frame_ms;
  if (!a.by_elevation.empty()) ++totals.frames_by_elevation;
  if (labels) {
    mask::MaskQuality frame;
    frame.add(a.mask.labels, *labels);
    totals.quality.add(frame);
    totals.frame_quality.push_back(frame);
    ++totals.labelled_frames;
  }
}

/// Raw scans: a sequence folder, one .bin or .pcd (labels from the sibling labels/ folder if
/// present), or a bag.
void run_scans(Augmenter& augmenter, const RunOptions& options, RunTotals& totals) {
  Frames frames(options);
  Outputs outputs(options, frames);
  const RowFallback fallback = frames.lone_scan() ? RowFallback::Refuse : RowFallback::ByElevation;
  Progress progress("augment", frames.size());
  Frame frame;
  for (std::size_t i = 0; frames.next(frame); ++i) {
    const auto start = std::chrono::steady_clock::now();
    const Scan& scan = frame.scan.points;
    if (scan.empty()) fail(frame.name, "empty scan (no points)");
    const auto a = naming(
        frame.name, [&] { return augmenter.raw_scan(scan, fallback); });  // a projection's refusal names the frame
    if (!a.by_elevation.empty())
      std::fprintf(stderr, "augment: warning: %s: projected by elevation (%s)\n", frame.name.c_str(),
                   a.by_elevation.c_str());
    // (No output point is a result: the network may say the static scene has no return anywhere.)
    if (a.input.returns() == 0) fail(frame.name, "no point of the scan falls in the network's image");
    outputs.write(frame, a);
    std::vector<std::uint32_t> truth;
    if (!frame.labels.empty()) truth = data::read_labels(frame.labels, (long long)scan.size());
    count(totals, scan, a, since_ms(start), frame.labels.empty() ? nullptr : &truth);
    progress.update(i + 1);
  }
  progress.finish();
  if (totals.frames_by_elevation > 0) {
    std::fprintf(
        stderr,
        "augment: warning: %zu of %zu frames projected by elevation, their lasers not found in their point order%s\n",
        totals.frames_by_elevation, totals.frames,
        2 * totals.frames_by_elevation > totals.frames
            ? " (most: are they KITTI HDL-64E scans stored laser by laser? else try --sensor hdl64)"
            : "");
  }
  outputs.finish();
}

/// Range images: a [3, H, W] or [N, 3, H, W] xyz .npy (the authors' KITTI layout).
void run_images(Augmenter& augmenter, const RunOptions& options, RunTotals& totals) {
  const auto images = data::read_xyz_images(options.in, data::PairLayout::KittiXyz);
  std::size_t n = images.shape[0];
  if (options.max_frames > 0) n = std::min(n, options.max_frames);
  const std::size_t h = images.shape[2], w = images.shape[3];
  const std::size_t pixels = std::size_t(augmenter.height()) * augmenter.width();
  std::vector<float> augmented;
  std::vector<std::uint32_t> mask(n * pixels, 0u);
  Progress progress("augment", n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const auto image = data::from_xyz_chw(images.xyz.data() + i * 3 * h * w, int(h), int(w));
    if (image.returns() == 0) fail(options.in, "image " + std::to_string(i) + " has no return");
    const auto a = augmenter.range_image(image);
    const auto chw = to_chw(a.output);
    augmented.insert(augmented.end(), chw.begin(), chw.end());
    Scan input;  // the sparse image's own points, in pixel order: one mask label each
    for (std::size_t p = 0; p < pixels; ++p) {
      if (!a.input.valid[p]) continue;
      mask[i * pixels + p] = a.mask.labels[input.size()];
      input.push_back({a.input.xyz[3 * p], a.input.xyz[3 * p + 1], a.input.xyz[3 * p + 2], 0.f});
    }
    if (options.png) {
      fs::create_directories(options.out / "png");
      char stem[32];
      std::snprintf(stem, sizeof stem, "%06zu", i);
      data::write_png(options.out / "png" / (std::string(stem) + ".png"),
                      mask::augmentation_picture(input, a.points, a.mask.labels));
    }
    count(totals, input, a, since_ms(start), nullptr);
    progress.update(i + 1);
  }
  progress.finish();
  const std::vector<std::size_t> shape = {n, 3, std::size_t(augmenter.height()), std::size_t(augmenter.width())};
  data::write_npy(options.out / "augmented.npy", shape, augmented);
  data::write_npy(options.out / "mask.npy", {n, shape[2], shape[3]}, mask);
}

}  // namespace

RunTotals run(Augmenter& augmenter, const RunOptions& options) {
  std::error_code ec;
  if (!fs::exists(options.in, ec)) fail_io(options.in, "no such file or folder");
  const bool to_bag = ros_io::is_bag(options.out);
  if (to_bag && (options.png || options.ply || options.npy))
    fail(options.out, "a bag holds no png/, ply/ or npy/ (write to a folder for them)");
  if (to_bag && options.in.extension() == ".npy")
    fail(options.out, "range images (.npy) augment into a folder, not a bag");
  if (is_registration(options.slam_points))
    fail(options.out, "--slam-points " + slam_points_name(options.slam_points) +
                          " is a registration, not points to write (glidr slam-eval); write masked, output or hybrid");
  if (to_bag) check_output_target(options.out);
  std::optional<OutputFolder> out;
  if (!to_bag) out.emplace(options.out);
  RunTotals totals;
  if (options.in.extension() == ".npy")
    run_images(augmenter, options, totals);
  else
    run_scans(augmenter, options, totals);
  if (out) out->keep();
  return totals;
}

nlohmann::json to_json(const RunTotals& t, const RunOptions& options, float tau) {
  const double frames = double(std::max<std::size_t>(t.frames, 1));
  nlohmann::json j = {{"frames", t.frames},
                      {"points_in", t.points_in},
                      {"points_out", t.points_out},
                      {"dynamic_points", t.dynamic},
                      {"ground_points", t.ground},
                      {"unlabelled_points", t.unlabelled},
                      {"frames_by_elevation", t.frames_by_elevation},
                      {"tau_m", tau},
                      {"infer_ms", t.infer_ms / frames},
                      {"frame_ms", t.frame_ms / frames},
                      {"out", options.out.string()}};
  // Mask quality only where there are labels: absent, not zero, otherwise.
  nlohmann::json per_frame = nlohmann::json::array();
  for (const auto& q : t.frame_quality) per_frame.push_back({q.true_positive, q.false_positive, q.false_negative});
  j["mask"] = t.labelled_frames == 0 ? nlohmann::json(nullptr)
                                     : nlohmann::json{{"frames", t.labelled_frames},
                                                      {"precision", t.quality.precision()},
                                                      {"recall", t.quality.recall()},
                                                      {"iou", t.quality.iou()},
                                                      {"per_frame", per_frame}};
  return j;
}

}  // namespace glidr::augment
