// Atomic writes, PLY and PNG output.
#include <png.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "core/atomic_file.hpp"
#include "data/ply.hpp"
#include "data/png.hpp"
#include "test_util.hpp"

namespace glidr::data {
namespace {

using test::TempDir;

std::size_t files_in(const std::filesystem::path& dir) {
  return std::size_t(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()));
}

TEST(AtomicFile, UncommittedWritesLeaveNothingBehind) {
  TempDir dir;
  write_text_atomically(dir / "keep.txt", "old");
  {
    AtomicFile file(dir / "keep.txt");
    file.write("new contents that never land");
  }  // destroyed without commit, as when a writer throws
  EXPECT_EQ(read_file(dir / "keep.txt"), "old");
  EXPECT_EQ(files_in(dir.path()), 1u);
  write_text_atomically(dir / "keep.txt", "new");
  EXPECT_EQ(read_file(dir / "keep.txt"), "new");
  EXPECT_EQ(files_in(dir.path()), 1u);
}

TEST(AtomicFile, UnwritableTargetsFailNamingThePath) {
  TempDir dir;
  EXPECT_ERROR_MENTIONS(write_text_atomically(dir / "no/such/dir/x.txt", "x"), "x.txt",
                        "output directory does not exist");
  EXPECT_ERROR_MENTIONS(read_file(dir / "absent.txt"), "absent.txt", "no such file");
  std::filesystem::create_directories(dir / "locked");
  ::chmod((dir / "locked").c_str(), 0500);
  if (::geteuid() != 0) {  // root writes anywhere; the permission test means something only for users
    EXPECT_ERROR_MENTIONS(write_text_atomically(dir / "locked/x.txt", "x"), "x.txt", "cannot write");
  }
  ::chmod((dir / "locked").c_str(), 0700);
}

TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemoved) {
  TempDir dir;
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // now a pid no process holds
  const std::string dead = std::to_string(child), self = std::to_string(::getpid());
  for (const std::string& name :
       std::vector<std::string>{".last.pt.tmp-" + dead + "-3", ".keep.tmp-" + self + "-0", ".init.tmp-1-0",
                                "plain.tmp-" + dead + "-0", ".odd.tmp-x-0", "last.pt"})
    test::write_bytes(dir / name, "x");
  EXPECT_EQ(remove_stale_temporaries(dir.path()), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / (".last.pt.tmp-" + dead + "-3")));
  EXPECT_EQ(files_in(dir.path()), 5u);  // this process's, init's, and the names AtomicFile never makes
}

TEST(Ply, RoundTripsPointsWithLabelsAndColours) {
  TempDir dir;
  const Scan points = {{1, 2, 3, 0.5f}, {-1, -2, -3, 1}};
  const std::vector<std::uint32_t> labels = {10, 40};
  const std::vector<Rgb> colours = {Rgb{255, 0, 0}, Rgb{0, 0, 255}};
  write_ply(dir / "a.ply", points, {&labels, &colours, true});
  const std::string bytes = read_file(dir / "a.ply");
  EXPECT_NE(bytes.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(bytes.find("property uint label"), std::string::npos);
  EXPECT_NE(bytes.find("property uchar red"), std::string::npos);
  const auto back = read_ply(dir / "a.ply");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].z, -3.f);
  EXPECT_EQ(back[0].intensity, 0.5f);

  write_text_atomically(dir / "cut.ply", bytes.substr(0, bytes.size() - 5));
  EXPECT_ERROR_MENTIONS(read_ply(dir / "cut.ply"), "cut.ply", "truncated");
  const std::vector<std::uint32_t> one_label = {1};
  EXPECT_ERROR_MENTIONS(write_ply(dir / "b.ply", points, {&one_label, nullptr, true}), "labels do not match");
  // Found by fuzz_ply: x as the last property made the reader copy y and z from past the vertex.
  write_text_atomically(dir / "x-last.ply",
                        "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nend_header\nabcd");
  EXPECT_ERROR_MENTIONS(read_ply(dir / "x-last.ply"), "x-last.ply", "consecutive float x, y, z");
}

TEST(Png, WritesAPictureLibpngReadsBack) {
  TempDir dir;
  RgbImage image(7, 3, {10, 20, 30});
  image.at(6, 2) = {255, 128, 0};
  write_png(dir / "a.png", image);
  std::FILE* file = std::fopen((dir / "a.png").c_str(), "rb");
  ASSERT_NE(file, nullptr);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, file);
  png_read_info(png, info);
  EXPECT_EQ(png_get_image_width(png, info), 7u);
  EXPECT_EQ(png_get_image_height(png, info), 3u);
  std::vector<png_byte> row(21);
  png_read_row(png, row.data(), nullptr);
  png_read_row(png, row.data(), nullptr);
  png_read_row(png, row.data(), nullptr);
  EXPECT_EQ(row[18], 255);
  EXPECT_EQ(row[19], 128);
  EXPECT_EQ(row[0], 10);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(file);
}

TEST(Png, ColourMapIsOrderedAndRangePictureMarksEmptyPixels) {
  EXPECT_LT(colour_map(0.f)[1], colour_map(0.5f)[1]);
  EXPECT_LT(colour_map(0.5f)[1], colour_map(1.f)[1]);
  EXPECT_EQ(colour_map(-3.f), colour_map(0.f));
  RangeImage ri(2, 16);
  ri.point_index[3] = 0;
  ri.range[3] = 10.f;
  const auto picture = range_image_picture(ri);
  EXPECT_EQ(picture.height, 4);  // rows drawn twice so the picture is a quarter as tall as wide
  EXPECT_EQ(picture.pixels[0], (Rgb{0, 0, 0}));
  EXPECT_NE(picture.pixels[3], (Rgb{0, 0, 0}));
  EXPECT_EQ(picture.pixels[3], picture.pixels[16 + 3]);
}

}  // namespace
}  // namespace glidr::data
