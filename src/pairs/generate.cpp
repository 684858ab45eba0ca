#include "pairs/generate.hpp"

#include <cstdio>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "data/npy.hpp"
#include "data/sequence.hpp"

namespace glidr::pairs {
namespace {

void make_dirs(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) fail(dir, "cannot create output folder");
}

/// Accumulates (N, 3, H, W) range images of both copies and writes them in chunks.
class PairImages {
 public:
  PairImages(std::filesystem::path dir, int first_index, int col_stride, const data::SensorProfile& sensor)
      : dir_(std::move(dir)), index_(first_index) {
    options_.sensor = sensor;
    options_.col_stride = col_stride;
  }
  void add(const PairFrame& frame) {
    append(frame.dynamic_points, dynamic_);
    append(frame.static_points, static_);
    ++count_;
  }
  void flush() {
    if (count_ == 0) return;
    const std::vector<std::size_t> shape = {count_, 3, std::size_t(height_), std::size_t(width_)};
    data::write_npy(dir_ / "dynamic" / (std::to_string(index_) + ".npy"), shape, dynamic_);
    data::write_npy(dir_ / "static" / (std::to_string(index_) + ".npy"), shape, static_);
    ++index_;
    count_ = 0;
    dynamic_.clear();
    static_.clear();
  }
  std::size_t pending() const { return count_; }

 private:
  void append(const Scan& points, std::vector<float>& out) {
    const auto image = data::project_image(points, nullptr, options_).image;
    height_ = image.height;
    width_ = image.width;
    const auto xyz = data::to_xyz_chw(image);
    out.insert(out.end(), xyz.begin(), xyz.end());
  }
  std::filesystem::path dir_;
  int index_;
  data::ImageOptions options_;
  int height_ = 0, width_ = 0;
  std::size_t count_ = 0;
  std::vector<float> dynamic_, static_;
};

std::uint64_t window_seed(std::uint64_t seed, int window) {
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ull + std::uint64_t(window) + 1;
  x = (x ^ (x >> 31)) * 0xBF58476D1CE4E5B9ull;
  return x ^ (x >> 29);
}

}  // namespace

std::string kitti_split(const std::string& sequence) {
  if (sequence == "03") return "val";
  for (const char* train : {"00", "01", "02", "04", "05", "06", "07", "09", "10"})
    if (sequence == train) return "train";
  return "test";
}

GenerateSummary generate_pairs(const GenerateOptions& o, const std::function<void(const FrameReport&)>& report) {
  if (o.window < 1 || o.pair.sectors < 2 || o.chunk < 1)
    throw Error("pairs: --window, --chunk must be positive and --sectors at least 2");
  const auto seq_dir = o.in / "sequences" / o.sequence;
  const auto seq = data::open_sequence(seq_dir);
  if (!seq.has_labels()) fail(seq_dir / "labels", "no labels: paired scans need SemanticKITTI labels");
  GenerateSummary summary;
  summary.split = o.split.empty() ? kitti_split(o.sequence) : o.split;
  const auto out_seq = o.out / "sequences" / o.sequence;
  for (const char* sub : {"velodyne", "labels", "static/velodyne", "static/labels"}) make_dirs(out_seq / sub);
  const auto pair_dir = o.out / "pairs" / summary.split;
  make_dirs(pair_dir / "dynamic");
  make_dirs(pair_dir / "static");
  int sequence_number = 0;
  try {
    sequence_number = std::stoi(o.sequence);
  } catch (const std::exception&) {
    fail(seq_dir, "sequence ids must be numbers (KITTI: 00-21)");
  }
  PairImages images(pair_dir, 100 * sequence_number, o.pair_col_stride, o.pair.sensor);
  Progress progress("pairs " + o.sequence, seq.frames());
  std::optional<SectorChoice> window_choice;
  bool any_movable = false;
  for (std::size_t f = 0; f < seq.frames(); ++f) {
    const auto scan = data::read_bin(seq.scans[f]);
    const auto labels = data::read_labels(seq.labels[f], (long long)scan.size());
    const int window = int(f) / o.window;
    if (int(f) % o.window == 0)
      window_choice =
          naming(seq.scans[f], [&] { return choose_sectors(scan, labels, o.pair, window_seed(o.seed, window)); });
    // Contiguity: within a window the first frame's choice holds (no valid choice: nothing moves).
    const PairFrame frame = naming(seq.scans[f], [&] {
      return make_pair(scan, labels, o.pair, window_choice ? window_choice : SectorChoice{}, 0);
    });
    const std::string name = seq.scans[f].stem().string();
    data::write_bin(out_seq / "velodyne" / (name + ".bin"), frame.dynamic_points);
    data::write_labels(out_seq / "labels" / (name + ".label"), frame.dynamic_labels);
    data::write_bin(out_seq / "static" / "velodyne" / (name + ".bin"), frame.static_points);
    data::write_labels(out_seq / "static" / "labels" / (name + ".label"), frame.static_labels);
    images.add(frame);
    if (int(images.pending()) == o.chunk) images.flush();
    any_movable = any_movable || frame.movable_objects > 0;
    summary.frames_with_insertion += frame.objects_moved > 0;
    ++summary.frames;
    report(
        {int(f), frame.choice, frame.objects_moved, frame.points_moved, frame.points_occluded, frame.movable_objects});
    progress.update(f + 1);
  }
  images.flush();
  progress.finish();
  if (!any_movable) {
    std::fprintf(stderr, "pairs: sequence %s has no movable objects: the dynamic copies equal the static ones\n",
                 o.sequence.c_str());
  }
  return summary;
}

}  // namespace glidr::pairs
