// The viewer's scene and page: what is read from scans, sequences and augmented folders, how it
// is decimated, and that the page carries exactly those points (decoded here independently of
// the page's own JavaScript). Rendering in a real browser is tested in tests/cli.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <limits>

#include "core/atomic_file.hpp"
#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "test_util.hpp"
#include "view/page.hpp"
#include "view/scene.hpp"

namespace glidr::view {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

/// Frame k: 25 points on a line x = i, y = k, z = -1 (metres), every 5th labelled moving, then
/// one NaN point and one 400 m away (left out by the scene).
Scan frame_points(int k) {
  Scan scan;
  for (int i = 0; i < 25; ++i) scan.push_back({float(i), float(k), -1.f, 0.5f});
  scan.push_back({std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f, 0.f});
  scan.push_back({400.f, 0.f, 0.f, 0.f});
  return scan;
}

std::vector<std::uint32_t> frame_labels(std::size_t n) {
  std::vector<std::uint32_t> labels(n, data::make_label(40, 0));                // road
  for (std::size_t i = 0; i < n; i += 5) labels[i] = data::make_label(252, 7);  // moving-car, instance 7
  labels[1] = 0;                                                                // unlabelled
  return labels;
}

/// A three-frame sequence with labels, KITTI camera poses and a calib whose Tr is not the identity.
fs::path write_sequence(const fs::path& dir, Eigen::Matrix4d* Tr_out = nullptr) {
  fs::create_directories(dir / "velodyne");
  fs::create_directories(dir / "labels");
  std::vector<Eigen::Matrix4d> poses;
  for (int k = 0; k < 3; ++k) {
    const std::string stem = "00000" + std::to_string(k);
    const Scan scan = frame_points(k);
    data::write_bin(dir / "velodyne" / (stem + ".bin"), scan);
    data::write_labels(dir / "labels" / (stem + ".label"), frame_labels(scan.size()));
    Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
    P(2, 3) = 1.5 * k;  // the camera moves along its z (forward)
    poses.push_back(P);
  }
  data::write_poses(dir / "poses.txt", poses);
  data::Calibration calib;
  calib.T_cam0_velo << 0, -1, 0, 0.1, 0, 0, -1, -0.05, 1, 0, 0, -0.3, 0, 0, 0, 1;  // KITTI's axes: x fwd -> z
  data::write_calib(dir / "calib.txt", calib);
  if (Tr_out) *Tr_out = calib.T_cam0_velo;
  return dir;
}

std::vector<std::uint8_t> decode_base64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : 63;
  };
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 3 < text.size(); i += 4) {
    const int a = value(text[i]), b = value(text[i + 1]);
    out.push_back(std::uint8_t(a << 2 | b >> 4));
    if (text[i + 2] == '=') break;
    const int c = value(text[i + 2]);
    out.push_back(std::uint8_t((b & 15) << 4 | c >> 2));
    if (text[i + 3] == '=') break;
    out.push_back(std::uint8_t((c & 3) << 6 | value(text[i + 3])));
  }
  return out;
}

/// The scene JSON inlined in a page.
nlohmann::json page_scene(const std::string& page) {
  const std::string open = "<script id=\"scene\" type=\"application/json\">";
  const auto begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  const auto end = page.find("</script>", begin);
  return nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

TEST(View, PointClassesFollowTheMaskAndSemanticKitti) {
  EXPECT_EQ(point_class(0), PointClass::Unlabelled);
  EXPECT_EQ(point_class(9), PointClass::Static);                          // the mask's static
  EXPECT_EQ(point_class(251), PointClass::Dynamic);                       // the mask's dynamic
  EXPECT_EQ(point_class(data::make_label(252, 3)), PointClass::Dynamic);  // moving-car with an instance
  EXPECT_EQ(point_class(data::make_label(259, 0)), PointClass::Dynamic);
  EXPECT_EQ(point_class(data::make_label(10, 3)), PointClass::Static);  // a parked car: movable, not moving
  EXPECT_EQ(point_class(data::make_label(0, 5)), PointClass::Unlabelled);
}

TEST(View, ASequenceGivesItsLabelledPointsAndLidarTrajectory) {
  TempDir dir;
  Eigen::Matrix4d Tr;
  const fs::path seq = write_sequence(dir / "seq", &Tr);
  const Scene scene = load_scene(seq, {});
  ASSERT_EQ(scene.frames.size(), 3u);
  EXPECT_TRUE(scene.has_trajectory);
  EXPECT_EQ(scene.classes_name, "labels (moving)");
  EXPECT_TRUE(scene.augmented_name.empty());
  for (int k = 0; k < 3; ++k) {
    const Frame& frame = scene.frames[k];
    ASSERT_EQ(frame.layers.size(), 1u);
    const Layer& input = frame.layers[0];
    EXPECT_EQ(input.total, 25u);  // the NaN and the 400 m point are left out
    ASSERT_EQ(input.points.size(), 25u);
    EXPECT_EQ(input.points[3], Eigen::Vector3f(3.f, float(k), -1.f));
    EXPECT_EQ(input.classes[0], PointClass::Dynamic);
    EXPECT_EQ(input.classes[1], PointClass::Unlabelled);
    EXPECT_EQ(input.classes[2], PointClass::Static);
    // The camera moved 1.5 m a frame along its z, which Tr says is the LiDAR's x.
    EXPECT_LT((frame.T_world_lidar.col(3).head<3>() - Eigen::Vector3d(1.5 * k, 0, 0)).norm(), 1e-9)
        << frame.T_world_lidar;
  }
}

TEST(View, FramesAndPointsAreDecimatedByAFixedStride) {
  TempDir dir;
  const fs::path seq = write_sequence(dir / "seq");
  Options options;
  options.max_points = 10;  // 25 points: every 3rd, 9 of them
  options.every = 2;
  const Scene scene = load_scene(seq, options);
  ASSERT_EQ(scene.frames.size(), 2u);
  EXPECT_EQ(scene.frames[1].stem, "000002");
  const Layer& layer = scene.frames[1].layers[0];
  ASSERT_EQ(layer.points.size(), 9u);
  EXPECT_EQ(layer.total, 25u);
  for (std::size_t j = 0; j < 9; ++j) EXPECT_EQ(layer.points[j].x(), float(3 * j));
  EXPECT_EQ(layer.classes[5], PointClass::Dynamic);  // point 15
  options.max_frames = 1;
  EXPECT_EQ(load_scene(seq, options).frames.size(), 1u);
}

TEST(View, APageCarriesTheScenesPointsAndLoadsNothing) {
  TempDir dir;
  const fs::path seq = write_sequence(dir / "a</script><b");  // a name that would end a script block
  const Scene scene = load_scene(seq, {});
  const std::string page = page_html(scene);
  EXPECT_EQ(page.find("<b\""), std::string::npos);
  for (const char* loads : {"http://", "https://", " src=", " href=", "fetch(", "XMLHttpRequest", "import "})
    EXPECT_EQ(page.find(loads), std::string::npos) << loads;
  const nlohmann::json j = page_scene(page);
  EXPECT_EQ(j["title"], seq.string());
  EXPECT_EQ(j["classes"], "labels (moving)");
  EXPECT_TRUE(j["trajectory"].get<bool>());
  ASSERT_EQ(j["frames"].size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& frame = j["frames"][k];
    for (int i = 0; i < 16; ++i)  // column-major
      EXPECT_DOUBLE_EQ(frame["pose"][i].get<double>(), scene.frames[k].T_world_lidar(i % 4, i / 4));
    const auto& layer = frame["layers"][0];
    const Layer& truth = scene.frames[k].layers[0];
    const auto bytes = decode_base64(layer["points"].get<std::string>());
    ASSERT_EQ(bytes.size(), truth.points.size() * 6);
    for (std::size_t p = 0; p < truth.points.size(); ++p)
      for (int axis = 0; axis < 3; ++axis) {
        const std::size_t at = (p * 3 + axis) * 2;
        const auto unit = std::int16_t(std::uint16_t(bytes[at] | bytes[at + 1] << 8));
        EXPECT_NEAR(unit * j["scale"].get<double>(), truth.points[p][axis], 0.0051);
      }
    const auto classes = decode_base64(layer["classes"].get<std::string>());
    ASSERT_EQ(classes.size(), truth.classes.size());
    for (std::size_t p = 0; p < classes.size(); ++p) EXPECT_EQ(classes[p], std::uint8_t(truth.classes[p]));
  }
  write_page(dir / "view.html", scene);
  EXPECT_EQ(read_file(dir / "view.html"), page);
}

TEST(View, AnAugmentedFolderShowsItsInputByTheMaskAndTheNetworksImages) {
  TempDir dir;
  const fs::path seq = write_sequence(dir / "seq");
  const fs::path aug = dir / "aug";
  fs::create_directories(aug / "velodyne");
  fs::create_directories(aug / "labels");
  fs::create_directories(aug / "npy");
  // Frames 1 and 2 only (as `augment --max-frames` from another start would), each input point
  // static but the first, dynamic; the network's image [3, 2, 2] has two pixels with a return.
  for (const std::string stem : {"000001", "000002"}) {
    data::write_bin(aug / "velodyne" / (stem + ".bin"), {{1.f, 2.f, 3.f, 0.f}});
    std::vector<std::uint32_t> mask(27, 9);
    mask[0] = 251;
    data::write_labels(aug / "labels" / (stem + ".label"), mask);
    data::write_npy(aug / "npy" / (stem + ".npy"), {3, 2, 2}, std::vector<float>{5, 0, 0, 6, 1, 0, 0, 2, 0, 0, 0, -1});
  }
  write_text_atomically(aug / "augment.json", R"({"in": "../seq", "slam_points": "masked"})");
  EXPECT_TRUE(is_augmented_folder(aug));
  EXPECT_FALSE(is_augmented_folder(seq));
  Scene scene = load_scene(aug, {});
  EXPECT_EQ(scene.classes_name, "mask");
  EXPECT_EQ(scene.augmented_name, "augmented static scan (network)");
  ASSERT_EQ(scene.frames.size(), 2u);
  const Frame& frame = scene.frames[0];
  EXPECT_EQ(frame.stem, "000001");
  EXPECT_LT((frame.T_world_lidar.col(3).head<3>() - Eigen::Vector3d(1.5, 0, 0)).norm(), 1e-9);  // the input's pose 1
  ASSERT_EQ(frame.layers.size(), 2u);
  EXPECT_EQ(frame.layers[0].points[4], Eigen::Vector3f(4.f, 1.f, -1.f));  // the input's own points
  EXPECT_EQ(frame.layers[0].classes[0], PointClass::Dynamic);
  EXPECT_EQ(frame.layers[0].classes[1], PointClass::Static);
  const Layer& augmented = frame.layers[1];
  ASSERT_EQ(augmented.points.size(), 2u);
  EXPECT_EQ(augmented.points[0], Eigen::Vector3f(5.f, 1.f, 0.f));
  EXPECT_EQ(augmented.points[1], Eigen::Vector3f(6.f, 2.f, -1.f));
  // Without npy/ the augmented layer is velodyne/, named by what augment wrote there.
  fs::remove_all(aug / "npy");
  scene = load_scene(aug, {});
  EXPECT_EQ(scene.augmented_name, "SLAM input (masked)");
  EXPECT_EQ(scene.frames[1].layers[1].points, Points3f{Eigen::Vector3f(1.f, 2.f, 3.f)});
  // --input overrides augment.json, and must hold the augmented stems.
  Options options;
  options.input = seq / "velodyne" / "000001.bin";
  EXPECT_ERROR_MENTIONS(load_scene(aug, options), "000001.bin", "has no scan 000002");
}

TEST(View, BadInputsFailNamingTheFile) {
  TempDir dir;
  EXPECT_ERROR_MENTIONS(load_scene(dir / "missing.bin", {}), "missing.bin", "no such file");
  write_text_atomically(dir / "notes.txt", "hello");
  EXPECT_ERROR_MENTIONS(load_scene(dir / "notes.txt", {}), "notes.txt", "not a scan");
  const fs::path seq = write_sequence(dir / "seq");
  Options options;
  options.every = 0;
  EXPECT_ERROR_MENTIONS(load_scene(seq, options), "every");
  data::write_poses(seq / "poses.txt", {Eigen::Matrix4d::Identity()});
  EXPECT_ERROR_MENTIONS(load_scene(seq, {}), "poses.txt", "1 poses for 3 scans");
  fs::remove(seq / "poses.txt");
  data::write_labels(seq / "labels" / "000001.label", {9, 9, 9});
  EXPECT_ERROR_MENTIONS(load_scene(seq, {}), "000001.label");
  const fs::path aug = dir / "aug";
  fs::create_directories(aug / "velodyne");
  data::write_bin(aug / "velodyne" / "000000.bin", {{1.f, 2.f, 3.f, 0.f}});
  write_text_atomically(aug / "augment.json", "{\"in\": ");
  EXPECT_ERROR_MENTIONS(load_scene(aug, {}), "augment.json", "not JSON");
  write_text_atomically(aug / "augment.json", "{\"slam_points\": \"masked\"}");
  EXPECT_ERROR_MENTIONS(load_scene(aug, {}), "augment.json", "no \"in\"");
  write_text_atomically(aug / "augment.json", "{\"in\": \"../gone\"}");
  EXPECT_ERROR_MENTIONS(load_scene(aug, {}), "gone", "no such file");
  fs::create_directories(aug / "npy");
  write_text_atomically(aug / "augment.json", "{\"in\": \"../seq\"}");
  data::write_npy(aug / "npy" / "000000.npy", {2, 2}, std::vector<float>{1, 2, 3, 4});
  EXPECT_ERROR_MENTIONS(load_scene(aug, {}), "000000.npy", "(3, H, W)");
  EXPECT_ERROR_MENTIONS(page_html(Scene{}), "no frame");
}

}  // namespace
}  // namespace glidr::view
