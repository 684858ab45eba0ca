// glidr augment: a sparse, dynamic scan in; the augmented static scan and the static/dynamic mask
// of the input points out (paper, Sec. 4). Scans (.bin), range images (.npy) or a whole sequence.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "augment/augmenter.hpp"
#include "augment/default_model.hpp"
#include "commands.hpp"
#include "data/atomic_file.hpp"
#include "data/error.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pair_dataset.hpp"
#include "data/png.hpp"
#include "data/ply.hpp"
#include "data/progress.hpp"
#include "data/sequence.hpp"
#include "image_options.hpp"
#include "mask/mask_picture.hpp"
#include "mask/mask_quality.hpp"

namespace glidr::cli {
namespace {

namespace fs = std::filesystem;

struct Flags {
  std::string model, in, out;
  bool png = false, ply = false, npy = false, json = false;
  float tau = mask::MaskOptions{}.tau;
  int threads = 0;
  std::size_t max_frames = 0;
};

/// Everything the frames of one run add up to.
struct Totals {
  std::size_t frames = 0, points_in = 0, points_out = 0, dynamic = 0, ground = 0, unlabelled = 0, labelled_frames = 0;
  double infer_ms = 0, frame_ms = 0;
  mask::MaskQuality quality;
};

/// Writes one frame's outputs under `out`: velodyne/STEM.bin, labels/STEM.label and, on request,
/// ply/, npy/ and png/.
void write_frame(const fs::path& out, const std::string& stem, const data::Scan& input, const augment::Augmented& a,
                 const Flags& flags) {
  std::vector<std::string> dirs = {"velodyne", "labels"};
  if (flags.ply) dirs.push_back("ply");
  if (flags.npy) dirs.push_back("npy");
  if (flags.png) dirs.push_back("png");
  for (const auto& dir : dirs) fs::create_directories(out / dir);
  data::write_bin(out / "velodyne" / (stem + ".bin"), a.points);
  data::write_labels(out / "labels" / (stem + ".label"), a.mask.labels);
  if (flags.ply) data::write_ply(out / "ply" / (stem + ".ply"), a.points);
  if (flags.npy) {
    // [3, H, W], zeros where the augmented scan has no point.
    std::vector<float> chw(a.output_xyz.size(), 0.f);
    const std::size_t pixels = a.valid.size();
    for (std::size_t p = 0; p < pixels; ++p)
      for (std::size_t c = 0; c < 3; ++c) chw[c * pixels + p] = a.has_output(p) ? a.output_xyz[3 * p + c] : 0.f;
    data::write_npy(out / "npy" / (stem + ".npy"), {3, std::size_t(a.height), std::size_t(a.width)}, chw);
  }
  if (flags.png) data::write_png(out / "png" / (stem + ".png"), mask::augmentation_picture(input, a.points, a.mask.labels));
}

void count(Totals& totals, const data::Scan& input, const augment::Augmented& a, double frame_ms,
           const std::vector<std::uint32_t>* labels) {
  ++totals.frames;
  totals.points_in += input.size();
  totals.points_out += a.points.size();
  totals.dynamic += a.mask.dynamic;
  totals.ground += a.mask.ground;
  totals.unlabelled += a.mask.unlabelled;
  totals.infer_ms += a.infer_ms;
  totals.frame_ms += frame_ms;
  if (labels) {
    totals.quality.add(a.mask.labels, *labels);
    ++totals.labelled_frames;
  }
}

double since_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// Raw scans: a sequence folder or one .bin (labels from the sibling labels/ folder if present).
void augment_scans(augment::Augmenter& augmenter, const fs::path& in, const Flags& flags, Totals& totals) {
  std::vector<fs::path> scans, labels;
  std::error_code ec;
  if (fs::is_directory(in, ec)) {
    const auto seq = data::open_sequence(in);
    scans = seq.scans;
    labels = seq.labels;
    for (const auto& extra : {seq.poses, seq.calib, seq.times}) {
      if (!extra.empty()) write_text_atomically(fs::path(flags.out) / extra.filename(), read_file(extra));
    }
  } else {
    scans = {in};
    const auto sibling = in.parent_path().parent_path() / "labels" / (in.stem().string() + ".label");
    if (fs::is_regular_file(sibling, ec)) labels = {sibling};
  }
  if (flags.max_frames > 0 && scans.size() > flags.max_frames) {
    scans.resize(flags.max_frames);
    if (!labels.empty()) labels.resize(flags.max_frames);
  }
  Progress progress("augment", scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const auto start = std::chrono::steady_clock::now();
    const auto scan = data::read_bin(scans[i]);
    if (scan.empty()) fail(scans[i], "empty scan (no points)");
    const auto a = augmenter.raw_scan(scan);
    // (No output point is a result: the network may say the static scene has no return anywhere.)
    if (std::count(a.valid.begin(), a.valid.end(), 1) == 0) fail(scans[i], "no point of the scan falls in the network's image");
    write_frame(flags.out, scans[i].stem().string(), scan, a, flags);
    std::vector<std::uint32_t> truth;
    if (!labels.empty()) truth = data::read_labels(labels[i], (long long)scan.size());
    count(totals, scan, a, since_ms(start), labels.empty() ? nullptr : &truth);
    progress.update(i + 1);
  }
  progress.finish();
}

/// Range images: a [3, H, W] or [N, 3, H, W] xyz .npy (the authors' KITTI layout). Writes
/// OUT/augmented.npy [N, 3, h, w] and OUT/mask.npy [N, h, w] uint32 (the .label encoding per
/// pixel of the network's image, 0 where the input had no return).
void augment_images(augment::Augmenter& augmenter, const fs::path& in, const Flags& flags, Totals& totals) {
  const auto images = data::read_xyz_images(in, data::PairLayout::KittiXyz);
  std::size_t n = images.shape[0];
  if (flags.max_frames > 0) n = std::min(n, flags.max_frames);
  const std::size_t h = images.shape[2], w = images.shape[3];
  const std::size_t pixels = std::size_t(augmenter.height()) * augmenter.width();
  std::vector<float> augmented(n * 3 * pixels, 0.f);
  std::vector<std::uint32_t> mask(n * pixels, 0u);
  Progress progress("augment", n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const auto image = data::from_xyz_chw(images.xyz.data() + i * 3 * h * w, int(h), int(w));
    if (image.returns() == 0) fail(in, "image " + std::to_string(i) + " has no return");
    const auto a = augmenter.range_image(image);
    std::size_t point = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
      if (!a.valid[p]) continue;
      if (a.has_output(p))
        for (std::size_t c = 0; c < 3; ++c) augmented[(i * 3 + c) * pixels + p] = a.output_xyz[3 * p + c];
      mask[i * pixels + p] = a.mask.labels[point++];
    }
    data::Scan input;
    for (std::size_t p = 0; p < pixels; ++p)
      if (a.valid[p]) input.push_back({a.input_xyz[3 * p], a.input_xyz[3 * p + 1], a.input_xyz[3 * p + 2], 0.f});
    if (flags.png) {
      fs::create_directories(fs::path(flags.out) / "png");
      char stem[32];
      std::snprintf(stem, sizeof stem, "%06zu", i);
      data::write_png(fs::path(flags.out) / "png" / (std::string(stem) + ".png"),
                      mask::augmentation_picture(input, a.points, a.mask.labels));
    }
    count(totals, input, a, since_ms(start), nullptr);
    progress.update(i + 1);
  }
  progress.finish();
  const std::vector<std::size_t> shape = {n, 3, std::size_t(augmenter.height()), std::size_t(augmenter.width())};
  data::write_npy(fs::path(flags.out) / "augmented.npy", shape, augmented);
  data::write_npy(fs::path(flags.out) / "mask.npy", {n, shape[2], shape[3]}, mask);
}

nlohmann::json report(const Totals& t, const Flags& flags) {
  const double frames = double(std::max<std::size_t>(t.frames, 1));
  nlohmann::json j = {{"frames", t.frames},
                      {"points_in", t.points_in},
                      {"points_out", t.points_out},
                      {"dynamic_points", t.dynamic},
                      {"ground_points", t.ground},
                      {"unlabelled_points", t.unlabelled},
                      {"tau_m", flags.tau},
                      {"infer_ms", t.infer_ms / frames},
                      {"frame_ms", t.frame_ms / frames},
                      {"out", flags.out}};
  // Mask quality only where there are labels: absent, not zero, otherwise.
  j["mask"] = t.labelled_frames == 0 ? nlohmann::json(nullptr)
                                     : nlohmann::json{{"frames", t.labelled_frames},
                                                      {"precision", t.quality.precision()},
                                                      {"recall", t.quality.recall()},
                                                      {"iou", t.quality.iou()}};
  return j;
}

}  // namespace

void register_augment(CLI::App& app) {
  auto* cmd = app.add_subcommand("augment", "Augmented static scan and static/dynamic mask from a sparse dynamic scan");
  auto flags = std::make_shared<Flags>();
  auto image = std::make_shared<ImageFlags>();
  cmd->add_option("--model", flags->model, "Checkpoint (default: $GLIDR_MODEL, else the shipped models/glidr-sparse-town/model.pt)");
  cmd->add_option("--in", flags->in, "A scan (.bin), range images (.npy, [N,]3,H,W xyz) or a sequence folder")->required();
  cmd->add_option("--out", flags->out, "Output folder (velodyne/, labels/, and ply/ npy/ png/ on request)")->required();
  cmd->add_flag("--png", flags->png, "Bird's-eye pictures: input, augmented scan, mask (dynamic blue, static red)");
  cmd->add_flag("--ply", flags->ply, "Also write the augmented scans as PLY");
  cmd->add_flag("--npy", flags->npy, "Also write the augmented range images as .npy [3, h, w]");
  cmd->add_option("--tau", flags->tau, "Mask threshold: metres along the ray from the augmented static scan")->capture_default_str();
  cmd->add_option("--threads", flags->threads, "Threads (0: all cores)")->capture_default_str();
  cmd->add_option("--max-frames", flags->max_frames, "Only the first N frames (0: all)")->capture_default_str();
  cmd->add_flag("--json", flags->json, "Print the summary as JSON");
  add_image_flags(cmd, image);
  cmd->callback([=] {
    if (!(flags->tau > 0)) throw CLI::ValidationError("--tau", "must be positive");
    augment::AugmentOptions options;
    options.image = image->resolve();
    options.mask.tau = flags->tau;
    options.threads = flags->threads;
    const fs::path in = flags->in;
    std::error_code ec;
    if (!fs::exists(in, ec)) fail(in, "no such file or folder");
    augment::Augmenter augmenter(flags->model.empty() ? augment::default_model() : std::filesystem::path(flags->model), options);
    OutputFolder out(flags->out);
    Totals totals;
    if (in.extension() == ".npy") {
      augment_images(augmenter, in, *flags, totals);
    } else {
      augment_scans(augmenter, in, *flags, totals);
    }
    out.keep();
    const auto j = report(totals, *flags);
    if (flags->json) {
      std::cout << j.dump() << "\n";
      return;
    }
    std::printf("%zu frames: %zu points in, %zu augmented static points out, %zu dynamic (tau %.2f m)\n", totals.frames,
                totals.points_in, totals.points_out, totals.dynamic, double(flags->tau));
    std::printf("%.1f ms per frame (network %.1f ms); wrote %s\n", j["frame_ms"].get<double>(), j["infer_ms"].get<double>(),
                flags->out.c_str());
    if (!j["mask"].is_null()) {
      std::printf("mask against the labels: precision %.3f, recall %.3f, IoU %.3f\n", totals.quality.precision(),
                  totals.quality.recall(), totals.quality.iou());
    }
  });
}

}  // namespace glidr::cli
