#include "data/pair_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>

#include "core/error.hpp"
#include "data/npy.hpp"
#include "data/projection.hpp"

namespace glidr::data {
namespace {

/// Maps i -> path for files named PREFIX{i}.npy in `dir`.
std::map<long, std::filesystem::path> numbered_files(const std::filesystem::path& dir, const std::string& prefix) {
  std::map<long, std::filesystem::path> files;
  const std::regex pattern(prefix + "([0-9]+)\\.npy");
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    std::smatch match;
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || !std::regex_match(name, match, pattern)) continue;
    const std::string digits = match[1];
    if (digits.size() - std::min(digits.find_first_not_of('0'), digits.size()) > 9)
      fail(entry.path(), "a pair-file number of more than 9 digits");
    const auto [at, fresh] = files.emplace(std::stol(digits), entry.path());
    if (!fresh) fail(entry.path(), "has the same number as " + at->second.filename().string());
  }
  return files;
}

}  // namespace

XyzImages read_xyz_images(const std::filesystem::path& path, PairLayout layout) {
  const NpyArray array = read_npy(path);
  std::vector<std::size_t> shape = array.shape;
  if (shape.size() == 3) shape.insert(shape.begin(), 1);
  const std::size_t channels = layout == PairLayout::KittiXyz ? 3 : 2;
  if (shape.size() != 4 || shape[1] != channels || shape[2] == 0 || shape[3] == 0) {
    fail(path, "expected an array of shape (N, " + std::to_string(channels) + ", H, W), found " + array.shape_string());
  }
  if (array.dtype != DType::Float32 && array.dtype != DType::Float64) {
    fail(path, "expected float32 or float64 coordinates, found " + dtype_name(array.dtype));
  }
  std::vector<float> values = array.to_float32();
  if (layout == PairLayout::KittiXyz) return {shape, std::move(values)};
  const std::size_t n = shape[0], h = shape[2], w = shape[3];
  std::vector<float> xyz(n * 3 * h * w);
  for (std::size_t i = 0; i < n; ++i) {
    const auto one = polar_to_xyz_chw(values.data() + i * 2 * h * w, int(h), int(w));
    std::copy(one.begin(), one.end(), xyz.begin() + std::ptrdiff_t(i * 3 * h * w));
  }
  shape[1] = 3;
  return {shape, std::move(xyz)};
}

PairDataset open_pair_dataset(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) fail_io(dir, "no such data set folder");
  PairDataset dataset;
  dataset.dir = dir;
  std::map<long, std::filesystem::path> dynamic, statics;
  if (std::filesystem::is_directory(dir / "dynamic", ec) && std::filesystem::is_directory(dir / "static", ec)) {
    dataset.layout = PairLayout::KittiXyz;
    dynamic = numbered_files(dir / "dynamic", "");
    statics = numbered_files(dir / "static", "");
  } else {
    dataset.layout = PairLayout::Polar;
    dynamic = numbered_files(dir, "d");
    statics = numbered_files(dir, "s");
  }
  if (dynamic.empty()) {
    fail(dir, "no pairs found (expected dynamic/{i}.npy + static/{i}.npy, or d{i}.npy + s{i}.npy)");
  }
  for (const auto& [i, path] : dynamic) {
    const auto twin = statics.find(i);
    if (twin == statics.end()) fail(path, "has no static twin");
    dataset.files.push_back({path, twin->second});
  }
  if (statics.size() != dynamic.size()) fail(dir, "has static files without dynamic twins");
  return dataset;
}

PairArrays load_pair_file(const PairFile& file, PairLayout layout) {
  XyzImages dynamic = read_xyz_images(file.dynamic, layout);
  XyzImages statics = read_xyz_images(file.static_, layout);
  if (dynamic.shape != statics.shape)
    fail(file.static_, "shape differs from its dynamic twin " + file.dynamic.string());
  for (float v : dynamic.xyz)
    if (!std::isfinite(v)) fail(file.dynamic, "holds non-finite coordinates");
  for (float v : statics.xyz)
    if (!std::isfinite(v)) fail(file.static_, "holds non-finite coordinates");
  PairArrays pairs;
  pairs.count = int(dynamic.shape[0]);
  pairs.height = int(dynamic.shape[2]);
  pairs.width = int(dynamic.shape[3]);
  pairs.dynamic_xyz = std::move(dynamic.xyz);
  pairs.static_xyz = std::move(statics.xyz);
  return pairs;
}

}  // namespace glidr::data
