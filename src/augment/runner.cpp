#include "augment/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pair_dataset.hpp"
#include "data/ply.hpp"
#include "data/png.hpp"
#include "data/sequence.hpp"
#include "mask/mask_picture.hpp"

namespace glidr::augment {
namespace {

namespace fs = std::filesystem;

double since_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// One frame's outputs under `out`: velodyne/STEM.bin, labels/STEM.label and, on request, ply/,
/// npy/ and png/.
void write_frame(const fs::path& out, const std::string& stem, const Scan& input, const Augmented& a, const RunOptions& options) {
  std::vector<std::string> dirs = {"velodyne", "labels"};
  if (options.ply) dirs.push_back("ply");
  if (options.npy) dirs.push_back("npy");
  if (options.png) dirs.push_back("png");
  for (const auto& dir : dirs) fs::create_directories(out / dir);
  const Scan points = slam_points(a, options.slam_points);
  data::write_bin(out / "velodyne" / (stem + ".bin"), points);
  data::write_labels(out / "labels" / (stem + ".label"), a.mask.labels);
  if (options.ply) data::write_ply(out / "ply" / (stem + ".ply"), points);
  if (options.npy) {
    data::write_npy(out / "npy" / (stem + ".npy"), {3, std::size_t(a.output.height), std::size_t(a.output.width)}, to_chw(a.output));
  }
  if (options.png) data::write_png(out / "png" / (stem + ".png"), mask::augmentation_picture(input, a.points, a.mask.labels));
}

void count(RunTotals& totals, const Scan& input, const Augmented& a, double frame_ms, const std::vector<std::uint32_t>* labels) {
  ++totals.frames;
  totals.points_in += input.size();
  totals.points_out += a.points.size();
  totals.dynamic += a.mask.dynamic;
  totals.ground += a.mask.ground;
  totals.unlabelled += a.mask.unlabelled;
  totals.infer_ms += a.infer_ms;
  totals.frame_ms += frame_ms;
  if (labels) {
    mask::MaskQuality frame;
    frame.add(a.mask.labels, *labels);
    totals.quality.add(frame);
    totals.frame_quality.push_back(frame);
    ++totals.labelled_frames;
  }
}

/// Raw scans: a sequence folder or one .bin (labels from the sibling labels/ folder if present).
void run_scans(Augmenter& augmenter, const RunOptions& options, RunTotals& totals) {
  std::vector<fs::path> scans, labels;
  std::error_code ec;
  if (fs::is_directory(options.in, ec)) {
    const auto seq = data::open_sequence(options.in);
    scans = seq.scans;
    labels = seq.labels;
    for (const auto& extra : {seq.poses, seq.calib, seq.times}) {
      if (!extra.empty()) write_text_atomically(options.out / extra.filename(), read_file(extra));
    }
  } else {
    scans = {options.in};
    const auto sibling = options.in.parent_path().parent_path() / "labels" / (options.in.stem().string() + ".label");
    if (fs::is_regular_file(sibling, ec)) labels = {sibling};
  }
  if (options.max_frames > 0 && scans.size() > options.max_frames) {
    scans.resize(options.max_frames);
    if (!labels.empty()) labels.resize(options.max_frames);
  }
  Progress progress("augment", scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const auto start = std::chrono::steady_clock::now();
    const auto scan = data::read_bin(scans[i]);
    if (scan.empty()) fail(scans[i], "empty scan (no points)");
    const auto a = naming(scans[i], [&] { return augmenter.raw_scan(scan); });  // a projection's refusal names the file
    // (No output point is a result: the network may say the static scene has no return anywhere.)
    if (a.input.returns() == 0) fail(scans[i], "no point of the scan falls in the network's image");
    write_frame(options.out, scans[i].stem().string(), scan, a, options);
    std::vector<std::uint32_t> truth;
    if (!labels.empty()) truth = data::read_labels(labels[i], (long long)scan.size());
    count(totals, scan, a, since_ms(start), labels.empty() ? nullptr : &truth);
    progress.update(i + 1);
  }
  progress.finish();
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
      data::write_png(options.out / "png" / (std::string(stem) + ".png"), mask::augmentation_picture(input, a.points, a.mask.labels));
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
  OutputFolder out(options.out);
  RunTotals totals;
  if (options.in.extension() == ".npy")
    run_images(augmenter, options, totals);
  else
    run_scans(augmenter, options, totals);
  out.keep();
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
