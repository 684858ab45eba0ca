// Inference on the real KITTI frame with small networks: shapes and counts, an identity network
// (a residual model whose last layer is zero) that must return its input exactly and find
// almost nothing dynamic, determinism, ensembles of checkpoints against their members run one by
// one and a brute-force median, and bad checkpoints, manifests and image sizes.
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>

#include "augment/augmenter.hpp"
#include "augment/default_model.hpp"
#include "augment/ensemble.hpp"
#include "augment/runner.hpp"
#include "core/error.hpp"
#include "data/kitti.hpp"
#include "mask/mask_quality.hpp"
#include "model/checkpoint.hpp"
#include "test_util.hpp"

namespace glidr::augment {
namespace {

/// Saves a small 16 x 128 network (initialised from `seed`); with `identity`, a residual one whose
/// output layer is zero (but for the return head's bias, `return_logit`: every pixel then has, or
/// lacks, a static return).
std::filesystem::path small_model(const test::TempDir& dir, bool identity, float return_logit = 10.f, int seed = 3,
                                  int width = 128) {
  torch::manual_seed(seed);
  model::NetOptions net;
  net.width = width;
  net.widths = {8, 16, 16, 32};
  net.decoder = {16, 8, 8};
  net.k = 6;
  net.residual = true;
  model::Generator generator(net);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : generator.module()->named_parameters()) {
      if (identity && p.key().rfind("decoder.9.", 0) == 0) p.value().zero_();
      if (p.key() == "decoder.9.bias") p.value()[3] = return_logit;
    }
  }
  model::CheckpointMeta meta;
  meta.config = {{"net", model::to_json(net)}};
  const auto path = dir / ((identity ? "identity" : "random") + std::to_string(int(return_logit)) + "-" +
                           std::to_string(seed) + "-" + std::to_string(width) + ".pt");
  model::save_checkpoint(path, generator, nullptr, meta);
  return path;
}

Scan real_scan() { return data::read_bin(test::kitti_sample() / "velodyne/000000.bin"); }

TEST(Augmenter, RawScanGivesOnePointPerValidPixelAndOneLabelPerInputPoint) {
  test::TempDir dir;
  AugmentOptions options;
  options.threads = 2;
  Augmenter augmenter(small_model(dir, false), options);
  EXPECT_EQ(augmenter.image_options().col_stride, 8);  // derived from the model: 1024 / 128
  EXPECT_EQ(augmenter.image_options().beam_stride, 4);
  const auto scan = real_scan();
  const auto a = augmenter.raw_scan(scan);
  ASSERT_EQ(a.input.height, 16);
  ASSERT_EQ(a.input.width, 128);
  const auto valid = a.input.returns();
  EXPECT_GT(valid, 1500);
  EXPECT_EQ(std::ptrdiff_t(a.points.size()), valid);
  ASSERT_EQ(a.mask.labels.size(), scan.size());
  EXPECT_GE(a.mask.unlabelled, a.stats.outside_fov);
  EXPECT_GT(a.mask.ground, scan.size() / 3);
  const auto again = augmenter.raw_scan(scan);
  EXPECT_EQ(again.output.xyz, a.output.xyz);
}

TEST(Augmenter, AnIdentityNetworkReturnsItsInputAndFindsAlmostNothingDynamic) {
  test::TempDir dir;
  Augmenter augmenter(small_model(dir, true), {});
  const auto a = augmenter.raw_scan(real_scan());
  for (std::size_t p = 0; p < a.input.valid.size(); ++p) {
    if (!a.input.valid[p]) continue;
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(a.output.xyz[3 * p + c], a.input.xyz[3 * p + c], 1e-4) << "pixel " << p;
  }
  // The input is nowhere dynamic, so nothing has the input's support.
  EXPECT_EQ(a.mask.dynamic, 0u);
  // Without it, raw points between the sampled columns that lie in front of both samples beside
  // them (thin structures, object edges) are flagged: 1.9 % of the frame.
  AugmentOptions unsupported;
  unsupported.mask.input_support = false;
  Augmenter blind(small_model(dir, true), unsupported);
  const auto b = blind.raw_scan(real_scan());
  EXPECT_GT(b.mask.dynamic, 0u);
  EXPECT_LT(double(b.mask.dynamic), 0.025 * double(b.mask.labels.size())) << b.mask.dynamic;
}

TEST(AugmentRun, ReportsEachLabelledFramesMaskCounts) {
  test::TempDir dir;
  Augmenter augmenter(small_model(dir, false), {});
  RunOptions options;
  options.in = test::kitti_sample();
  options.out = dir / "out";
  const auto totals = run(augmenter, options);
  const auto j = to_json(totals, options, 1.f);
  ASSERT_EQ(j["mask"]["frames"], 3);
  ASSERT_EQ(j["mask"]["per_frame"].size(), 3u);
  std::int64_t tp = 0, fp = 0, fn = 0;
  for (const auto& f : j["mask"]["per_frame"])
    tp += f[0].get<std::int64_t>(), fp += f[1].get<std::int64_t>(), fn += f[2].get<std::int64_t>();
  EXPECT_EQ(tp, totals.quality.true_positive);
  EXPECT_EQ(fp, totals.quality.false_positive);
  EXPECT_EQ(fn, totals.quality.false_negative);
  EXPECT_GT(tp + fn, 1000);  // the frames' parked cars
  // Each frame's counts from the mask it wrote and its labels, in order.
  for (int f = 0; f < 3; ++f) {
    const std::string stem = "00000" + std::to_string(f);
    const auto written = data::read_labels(options.out / "labels" / (stem + ".label"));
    mask::MaskQuality expected;
    expected.add(written,
                 data::read_labels(test::kitti_sample() / "labels" / (stem + ".label"), (long long)written.size()));
    EXPECT_EQ(j["mask"]["per_frame"][f],
              nlohmann::json({expected.true_positive, expected.false_positive, expected.false_negative}))
        << stem;
  }
}

TEST(Augmenter, WhereTheReturnHeadSeesNoStaticReturnTheInputIsDynamic) {
  test::TempDir dir;
  AugmentOptions per_point;  // each point's own test: the object vote makes what is not vehicle-shaped static
  per_point.mask.objects.rule = mask::ObjectRule::None;
  Augmenter augmenter(small_model(dir, true, -10.f), per_point);
  const auto a = augmenter.raw_scan(real_scan());
  // No pixel keeps a static point, so every point off the ground lies in front of "nothing".
  EXPECT_TRUE(a.points.empty());
  EXPECT_EQ(std::count(a.empty.begin(), a.empty.end(), 1), a.input.returns());
  EXPECT_EQ(a.output.returns(), 0);
  EXPECT_EQ(a.mask.dynamic + a.mask.ground + a.mask.unlabelled, a.mask.labels.size());
  EXPECT_GT(a.mask.dynamic, a.mask.labels.size() / 4);
}

TEST(Augmenter, RangeImagesAreSparsifiedToTheModel) {
  test::TempDir dir;
  Augmenter augmenter(small_model(dir, true), {});
  const auto full = data::project(real_scan(), nullptr, data::sensor_profile("hdl64")).image;
  const auto a = augmenter.range_image(full);
  const auto sparse = data::sparsify(full, data::kSparseBeamStride, data::kSparseColStride);
  EXPECT_EQ(int(a.points.size()), sparse.returns());
  EXPECT_EQ(a.mask.labels.size(), a.points.size());
  EXPECT_ERROR_MENTIONS(augmenter.range_image(data::RangeImage(65, 1024)), "65 x 1024", "16 x 128");
}

TEST(Augmenter, BadCheckpointsAndImageSizesFailNamingTheFile) {
  test::TempDir dir;
  const auto model = small_model(dir, false);
  AugmentOptions options;
  options.image.col_stride = 4;
  options.image.beam_stride = 4;
  EXPECT_ERROR_MENTIONS(Augmenter(model, options), "random10-3-128.pt", "16 x 128", "16 x 256");
  test::write_bytes(dir / "corrupt.pt", "not a checkpoint");
  EXPECT_ERROR_MENTIONS(Augmenter(dir / "corrupt.pt", {}), "corrupt.pt");
  EXPECT_ERROR_MENTIONS(Augmenter(dir / "absent.pt", {}), "absent.pt");
}

/// The oracle of median_of_members: per node, every member's (range, member) pair, an empty
/// output at +inf, fully sorted; the lower median's member.
Inference brute_force_median(const std::vector<Inference>& members) {
  Inference out;
  const std::size_t nodes = members.front().empty.size();
  for (std::size_t p = 0; p < nodes; ++p) {
    std::vector<std::pair<float, std::size_t>> ranges;
    for (std::size_t k = 0; k < members.size(); ++k) {
      const float* q = members[k].xyz.data() + 3 * p;
      const float range = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);  // as the mask's test takes it
      ranges.emplace_back(members[k].empty[p] || std::isnan(range) ? std::numeric_limits<float>::infinity() : range, k);
    }
    std::sort(ranges.begin(), ranges.end());
    const auto& chosen = members[ranges[(members.size() - 1) / 2].second];
    out.xyz.insert(out.xyz.end(), chosen.xyz.begin() + 3 * std::ptrdiff_t(p),
                   chosen.xyz.begin() + 3 * std::ptrdiff_t(p) + 3);
    out.empty.push_back(chosen.empty[p]);
  }
  return out;
}

/// Bit for bit, so that a NaN equals itself.
bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(MedianOfMembers, IsTheBruteForceMedianAndForOddCountsTheMembersMajorityVote) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coordinate(-30.f, 30.f);
  for (int count = 1; count <= 6; ++count) {
    SCOPED_TRACE(count);
    std::vector<Inference> members(static_cast<std::size_t>(count));
    constexpr std::size_t kNodes = 500;
    for (auto& m : members) {
      for (std::size_t i = 0; i < 3 * kNodes; ++i) m.xyz.push_back(coordinate(rng));
      for (std::size_t p = 0; p < kNodes; ++p) m.empty.push_back(rng() % 5 == 0);
    }
    std::copy_n(members[count - 1].xyz.begin(), 3, members[0].xyz.begin());  // a tie at node 0 when count > 1
    members[0].xyz[3] = std::numeric_limits<float>::quiet_NaN();             // node 1: a member's NaN ranks as empty
    members[0].empty[1] = 0;
    const auto combined = median_of_members(members);
    const auto expected = brute_force_median(members);
    ASSERT_TRUE(same_bits(combined.xyz, expected.xyz));
    ASSERT_EQ(combined.empty, expected.empty);
    if (count % 2 == 0) continue;
    // The mask's test at a pixel: an input point at range r is in front of the output by tau.
    for (std::size_t p = 0; p < kNodes; ++p) {
      const float r = std::abs(coordinate(rng)), tau = 0.5f;
      const auto in_front = [&](const Inference& m) {
        const float* q = m.xyz.data() + 3 * p;
        return m.empty[p] || !(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) <= r + tau);  // NaN: in front
      };
      const auto votes = std::count_if(members.begin(), members.end(), in_front);
      ASSERT_EQ(in_front(combined), 2 * votes > count) << "node " << p;
    }
  }
}

TEST(Ensemble, AugmentsAsTheMedianOfItsMembersRunOneByOne) {
  test::TempDir dir;
  const std::vector<std::filesystem::path> members = {small_model(dir, false, 0.f, 3), small_model(dir, false, 0.f, 4),
                                                      small_model(dir, false, 0.f, 5)};
  test::write_bytes(dir / "ensemble.json", R"({"ensemble": [")" + members[0].filename().string() + R"(", ")" +
                                               members[1].filename().string() + R"(", ")" +
                                               members[2].filename().string() + R"("]})");
  const auto scan = real_scan();
  std::vector<Inference> alone;
  for (const auto& member : members) {
    Augmenter augmenter(member, {});
    const auto a = augmenter.raw_scan(scan);
    alone.push_back({a.output.xyz, a.empty});
  }
  ASSERT_NE(alone[0].xyz, alone[1].xyz);  // the members differ
  // The random return heads (bias 0) disagree, so the vote over "no static return" decides pixels.
  ASSERT_NE(alone[0].empty, alone[1].empty);
  ASSERT_NE(alone[1].empty, alone[2].empty);
  Augmenter ensemble(dir / "ensemble.json", {});
  const auto a = ensemble.raw_scan(scan);
  const auto expected = brute_force_median(alone);
  EXPECT_EQ(a.output.xyz, expected.xyz);
  EXPECT_EQ(a.empty, expected.empty);
  EXPECT_EQ(a.mask.labels.size(), scan.size());
  // A manifest of one member is that member.
  test::write_bytes(dir / "one.json", R"({"ensemble": [")" + members[1].filename().string() + R"("]})");
  Augmenter one(dir / "one.json", {});
  EXPECT_EQ(one.raw_scan(scan).output.xyz, alone[1].xyz);
}

TEST(Ensemble, BadManifestsFailNamingTheManifest) {
  test::TempDir dir;
  const auto member = small_model(dir, false).filename().string();
  const auto wide = small_model(dir, false, 10.f, 3, 256).filename().string();
  const auto manifest = [&](const std::string& text) {
    test::write_bytes(dir / "bad.json", text);
    return dir / "bad.json";
  };
  EXPECT_ERROR_MENTIONS(Augmenter(dir / "absent.json", {}), "absent.json");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": [\"a.pt\""), {}), "bad.json", "not JSON");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("[\"" + member + "\"]"), {}), "bad.json", "\"ensemble\" list");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": \"" + member + "\"}"), {}), "bad.json", "\"ensemble\" list");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": []}"), {}), "bad.json", "1 to 16", "not 0");
  std::string seventeen = "{\"ensemble\": [";
  for (int i = 0; i < 17; ++i) seventeen += (i ? ", \"" : "\"") + member + "\"";
  EXPECT_ERROR_MENTIONS(Augmenter(manifest(seventeen + "]}"), {}), "bad.json", "not 17");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": [3]}"), {}), "bad.json", "not a path");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": [\"\"]}"), {}), "bad.json", "not a path");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": [\"" + member + "\", \"gone.pt\"]}"), {}), "bad.json",
                        "gone.pt", "no such checkpoint");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": [\"bad.json\"]}"), {}), "bad.json", "a manifest");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": [\"" + member + "\", \"" + wide + "\"]}"), {}), "bad.json",
                        wide.c_str(), "16 x 256", "16 x 128");
  test::write_bytes(dir / "corrupt.pt", "not a checkpoint");
  EXPECT_ERROR_MENTIONS(Augmenter(manifest("{\"ensemble\": [\"" + member + "\", \"corrupt.pt\"]}"), {}), "bad.json",
                        "corrupt.pt");
}

/// Sets an environment variable for one scope, restoring what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// That it beats the identity: tests/eval, DefaultModel.BeatsTheIdentityOnATownItNeverSaw.
TEST(DefaultModel, IsTheShippedModelUnlessTheEnvironmentNamesOne) {
  {
    ScopedEnv unset("GLIDR_MODEL", nullptr);
    const auto path = default_model();
    EXPECT_EQ(path.parent_path().filename(), "glidr-sparse-town");
    EXPECT_NO_THROW(Augmenter(path, {}));  // a loadable checkpoint, not only a file
  }
  test::TempDir dir;
  test::write_bytes(dir / "mine.pt", "x");
  {
    ScopedEnv mine("GLIDR_MODEL", (dir / "mine.pt").c_str());
    EXPECT_EQ(default_model(), dir / "mine.pt");
  }
  {
    ScopedEnv empty("GLIDR_MODEL", "");
    EXPECT_ERROR_MENTIONS(default_model(), "GLIDR_MODEL", "empty");
  }
  {
    ScopedEnv missing("GLIDR_MODEL", (dir / "absent.pt").c_str());
    EXPECT_ERROR_MENTIONS(default_model(), "absent.pt");
  }
}

TEST(ShippedModels, EachHasItsRunNotesAndAugmentsTheRealScan) {
  const auto scan = real_scan();
  int models = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(GLIDR_SOURCE_DIR) / "models")) {
    SCOPED_TRACE(entry.path().string());
    for (const char* file : {"model.pt", "RUN.md", "losses.csv"})
      EXPECT_TRUE(std::filesystem::exists(entry.path() / file)) << file;
    Augmenter augmenter(entry.path() / "model.pt", {});
    const auto a = augmenter.raw_scan(scan);
    EXPECT_EQ(a.mask.labels.size(), scan.size());
    ASSERT_GT(a.points.size(), 1000u);
    for (const auto& p : a.points) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    ++models;
  }
  EXPECT_GE(models, 3);  // GLiDR, Graph and the best baseline (ConvNets)
}

}  // namespace
}  // namespace glidr::augment
