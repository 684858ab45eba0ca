// `glidr view` as a user runs it: an augmented sequence's page, rendered by a real headless
// Chromium (Debian's, installed by scripts/setup.sh), shows the mask's colours; bad inputs are
// one-line errors that write nothing.
#include <png.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "test_util.hpp"

namespace glidr {
namespace {

using test::TempDir;

struct Picture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // [height * width * 3]
};

Picture read_png(const std::filesystem::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Picture picture;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return picture;
  image.format = PNG_FORMAT_RGB;
  picture.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, picture.rgb.data(), 0, nullptr)) return {};
  picture.width = int(image.width);
  picture.height = int(image.height);
  return picture;
}

/// Pixels within 40 of `rgb` in every channel.
int pixels_near(const Picture& picture, std::array<int, 3> rgb) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < picture.rgb.size(); i += 3)
    n += std::abs(picture.rgb[i] - rgb[0]) < 40 && std::abs(picture.rgb[i + 1] - rgb[1]) < 40 &&
         std::abs(picture.rgb[i + 2] - rgb[2]) < 40;
  return n;
}

/// Headless Chromium's screenshot of `page` (with its URL hash), offline and without the GPU.
Picture screenshot(const TempDir& dir, const std::filesystem::path& page, const std::string& hash) {
  const auto png = dir / "shot.png";
  std::filesystem::remove(png);
  const std::string command =
      "timeout 120 chromium --headless --no-sandbox --use-angle=swiftshader "
      "--enable-unsafe-swiftshader --user-data-dir=" +
      (dir / "chromium").string() + " --window-size=800,600 --virtual-time-budget=5000 --screenshot=" + png.string() +
      " 'file://" + page.string() + "#" + hash + "' >/dev/null 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  return read_png(png);
}

/// The page's body after its scripts ran (its data-status says "rendered" or the error).
std::string rendered_body(const TempDir& dir, const std::filesystem::path& page, const std::string& hash) {
  const std::string command =
      "timeout 120 chromium --headless --no-sandbox --use-angle=swiftshader "
      "--enable-unsafe-swiftshader --user-data-dir=" +
      (dir / "chromium").string() + " --virtual-time-budget=5000 --dump-dom 'file://" + page.string() + "#" + hash +
      "' 2>/dev/null";
  std::string out;
  if (std::FILE* pipe = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
    ::pclose(pipe);
  }
  const auto begin = out.find("<body");
  return begin == std::string::npos ? out.substr(0, 200) : out.substr(begin, out.find('>', begin) - begin + 1);
}

#ifdef GLIDR_HAS_TORCH
TEST(View, ChromiumRendersAnAugmentedSequenceInTheMasksColours) {
  TempDir dir;
  auto run =
      test::run_glidr("simulate --preset town-tiny --sequences 1 --frames 3 --out " + (dir / "sim").string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  run = test::run_glidr("augment --in " + (dir / "sim/sequences/00").string() + " --sensor sim-hdl64 --out " +
                            (dir / "aug").string() + " --threads 2 --json",
                        dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_GT(nlohmann::json::parse(run.out)["dynamic_points"].get<int>(), 100);
  const auto page = dir / "view.html";
  run = test::run_glidr("view --in " + (dir / "aug").string() + " --out " + page.string() + " --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto summary = nlohmann::json::parse(run.out);
  EXPECT_EQ(summary["frames"], 3);
  EXPECT_EQ(summary["classes"], "mask");
  EXPECT_TRUE(summary["trajectory"].get<bool>());

  EXPECT_NE(rendered_body(dir, page, "colour=mask").find("data-status=\"rendered\""), std::string::npos)
      << rendered_body(dir, page, "colour=mask");
  // The canvas alone (ui=0 hides the panel and its legend swatches): the input by the mask.
  const Picture mask = screenshot(dir, page, "colour=mask&layers=input&ui=0");
  ASSERT_EQ(mask.width, 800);
  const std::array<int, 3> dynamic{20, 60, 230}, stat{220, 40, 40};
  EXPECT_GT(pixels_near(mask, dynamic), 30);
  EXPECT_GT(pixels_near(mask, stat), 1000);
  // By height, no point is in either colour; with no layer, the canvas is blank.
  const Picture height = screenshot(dir, page, "colour=height&layers=input&ui=0");
  EXPECT_EQ(pixels_near(height, dynamic) + pixels_near(height, stat), 0);
  EXPECT_GT(height.width * height.height - pixels_near(height, {255, 255, 255}), 1000);
  const Picture blank = screenshot(dir, page, "layers=none&ui=0");
  EXPECT_EQ(pixels_near(blank, {255, 255, 255}), 800 * 600);
}
#endif

TEST(View, ARealSequenceRendersAndBadInputsAreOneLineErrors) {
  TempDir dir;
  const auto seq = std::filesystem::path(GLIDR_SHARED_DIR) / "data" / "kitti-00-frames-0-49" / "sequences" / "00";
  const auto page = dir / "k.html";
  auto run = test::run_glidr("view --in " + seq.string() + " --out " + page.string() + " --every 10 --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(nlohmann::json::parse(run.out)["frames"], 5);
  EXPECT_NE(rendered_body(dir, page, "frame=4").find("data-frame=\"000040\""), std::string::npos);
  // No labels: coloured by height, in none of the mask's colours, and the points drawn.
  const Picture height = screenshot(dir, page, "frame=4&ui=0");
  ASSERT_EQ(height.width, 800);
  EXPECT_GT(800 * 600 - pixels_near(height, {255, 255, 255}), 2000);
  EXPECT_EQ(pixels_near(height, {20, 60, 230}) + pixels_near(height, {220, 40, 40}), 0);
  const auto one_line = [](const test::GlidrRun& r, int code, const std::string& what) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  };
  one_line(test::run_glidr("view --in " + (dir / "gone").string() + " --out " + (dir / "v.html").string(), dir), 1,
           "gone");
  one_line(test::run_glidr("view --in " + seq.string() + " --out " + (dir / "no/such/v.html").string(), dir), 1,
           "v.html");
  one_line(test::run_glidr("view --in " + seq.string() + " --every 0 --out " + (dir / "v.html").string(), dir), 2,
           "every");
  std::filesystem::create_directories(dir / "aug/velodyne");
  std::filesystem::copy_file(seq / "velodyne" / "000000.bin", dir / "aug/velodyne/000000.bin");
  write_text_atomically(dir / "aug/augment.json", "[1, 2");
  one_line(test::run_glidr("view --in " + (dir / "aug").string() + " --out " + (dir / "v.html").string(), dir), 1,
           "augment.json");
  EXPECT_FALSE(std::filesystem::exists(dir / "v.html"));
}

}  // namespace
}  // namespace glidr
