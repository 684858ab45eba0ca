// PCD files: ascii, binary and binary_compressed against clouds built byte by byte (compressed by
// liblzf, an independent LZF implementation), the real PCL files in shared/, bad input.
#include <lzf.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "core/atomic_file.hpp"
#include "data/kitti.hpp"
#include "data/pcd.hpp"
#include "data/sequence.hpp"
#include "test_util.hpp"

namespace glidr::data {
namespace {

using test::TempDir;

const Scan kCloud = {
    {1.5f, -2.f, 0.25f, 0.5f}, {-40.f, 3.f, -1.75f, 0.f}, {0.f, 0.f, 0.f, 1.f}, {7.f, 8.f, 9.f, 0.125f}};

std::string header(const std::string& fields, const std::string& sizes, const std::string& types, std::size_t width,
                   std::size_t height, const std::string& data) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " << fields << "\nSIZE " << sizes << "\nTYPE "
    << types << "\nCOUNT";
  for (std::istringstream f(fields); f >> std::ws && !f.eof();) {
    std::string name;
    f >> name;
    h << " 1";
  }
  h << "\nWIDTH " << width << "\nHEIGHT " << height << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << width * height
    << "\nDATA " << data << "\n";
  return h.str();
}

template <class T>
void append(std::string& bytes, T value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
}

void expect_cloud(const Scan& read, const Scan& expected) {
  ASSERT_EQ(read.size(), expected.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].x, expected[i].x) << i;
    EXPECT_EQ(read[i].y, expected[i].y) << i;
    EXPECT_EQ(read[i].z, expected[i].z) << i;
    EXPECT_EQ(read[i].intensity, expected[i].intensity) << i;
  }
}

/// The fields of a PCL-style cloud: a padding field, x y z as float64, a uint16 intensity and a
/// uint8 ring after them: every point of kCloud with intensity * 1000 as an integer.
struct MixedCloud {
  Scan expected;
  std::string point_major, field_major;  // binary and binary_compressed bodies (uncompressed)
};

MixedCloud mixed_cloud() {
  MixedCloud m;
  for (const auto& p : kCloud) m.expected.push_back({p.x, p.y, p.z, std::round(p.intensity * 1000.f)});
  for (const auto& p : m.expected) {
    append<std::uint32_t>(m.point_major, 0xDEADBEEF);
    append<double>(m.point_major, p.x);
    append<double>(m.point_major, p.y);
    append<double>(m.point_major, p.z);
    append<std::uint16_t>(m.point_major, std::uint16_t(p.intensity));
    append<std::uint8_t>(m.point_major, 3);
  }
  for (std::size_t i = 0; i < m.expected.size(); ++i) append<std::uint32_t>(m.field_major, 0xDEADBEEF);
  for (const auto& p : m.expected) append<double>(m.field_major, p.x);
  for (const auto& p : m.expected) append<double>(m.field_major, p.y);
  for (const auto& p : m.expected) append<double>(m.field_major, p.z);
  for (const auto& p : m.expected) append<std::uint16_t>(m.field_major, std::uint16_t(p.intensity));
  for (std::size_t i = 0; i < m.expected.size(); ++i) append<std::uint8_t>(m.field_major, 3);
  return m;
}

const char* kMixedFields = "_ x y z intensity ring";
const char* kMixedSizes = "4 8 8 8 2 1";
const char* kMixedTypes = "U F F F U U";

/// liblzf's compression of `raw` as PCL's binary_compressed body: the two sizes, then the data.
std::string compressed_body(const std::string& raw) {
  std::string out(raw.size() * 2 + 64, '\0');
  const unsigned size = lzf_compress(raw.data(), unsigned(raw.size()), out.data(), unsigned(out.size()));
  EXPECT_GT(size, 0u);
  std::string body;
  append<std::uint32_t>(body, size);
  append<std::uint32_t>(body, std::uint32_t(raw.size()));
  return body + out.substr(0, size);
}

TEST(Pcd, WriteThenReadIsExactAndPclsBinaryLayout) {
  TempDir dir;
  write_pcd(dir / "a.pcd", kCloud);
  expect_cloud(read_pcd(dir / "a.pcd"), kCloud);
  // The body is the points as KITTI stores them, after a PCL v0.7 header.
  const std::string file = read_file(dir / "a.pcd");
  const std::string expected_header = header("x y z intensity", "4 4 4 4", "F F F F", 4, 1, "binary");
  ASSERT_GE(file.size(), 64u);
  EXPECT_EQ(file.substr(file.size() - 64), std::string(reinterpret_cast<const char*>(kCloud.data()), 64));
  EXPECT_NE(file.find("DATA binary\n"), std::string::npos);
  EXPECT_EQ(file.substr(file.find("VERSION")),
            expected_header.substr(expected_header.find("VERSION")) + file.substr(file.size() - 64));
}

TEST(Pcd, AsciiBinaryAndCompressedOfOneCloudReadAlike) {
  TempDir dir;
  const MixedCloud m = mixed_cloud();
  std::string ascii = header(kMixedFields, kMixedSizes, kMixedTypes, 4, 1, "ascii");
  for (const auto& p : m.expected) {
    std::ostringstream line;
    line.precision(9);
    line << "3735928559 " << p.x << " " << p.y << " " << p.z << " " << p.intensity << " 3\n";
    ascii += line.str();
  }
  test::write_bytes(dir / "ascii.pcd", ascii);
  test::write_bytes(dir / "binary.pcd", header(kMixedFields, kMixedSizes, kMixedTypes, 4, 1, "binary") + m.point_major);
  test::write_bytes(dir / "compressed.pcd", header(kMixedFields, kMixedSizes, kMixedTypes, 4, 1, "binary_compressed") +
                                                compressed_body(m.field_major));
  expect_cloud(read_pcd(dir / "ascii.pcd"), m.expected);
  expect_cloud(read_pcd(dir / "binary.pcd"), m.expected);
  expect_cloud(read_pcd(dir / "compressed.pcd"), m.expected);
}

TEST(Pcd, CompressedBackReferencesThatOverlapThemselvesDecodeAsRuns) {
  // Hand-made LZF: a literal of 4 bytes (one float), then a back-reference 4 bytes back of length
  // 44 (3 bits 7 -> 7 + 35 = 42, + 2) that copies over itself: 12 equal floats.
  const float value = -3.5f;
  std::string lzf;
  lzf += char(3);
  lzf.append(reinterpret_cast<const char*>(&value), 4);
  lzf += char(7 << 5);  // length 7: the next byte adds to it; offset high bits 0
  lzf += char(35);
  lzf += char(3);  // offset low byte: 3 + 1 = 4 bytes back
  std::string body;
  append<std::uint32_t>(body, std::uint32_t(lzf.size()));
  append<std::uint32_t>(body, 48);
  TempDir dir;
  test::write_bytes(dir / "runs.pcd", header("x y z", "4 4 4", "F F F", 4, 1, "binary_compressed") + body + lzf);
  const Scan read = read_pcd(dir / "runs.pcd");
  ASSERT_EQ(read.size(), 4u);
  for (const auto& p : read) {
    EXPECT_EQ(p.x, value);
    EXPECT_EQ(p.z, value);
    EXPECT_EQ(p.intensity, 0.f);  // no intensity field
  }
}

TEST(Pcd, OrganisedCloudsReadRowAfterRowKeepingNaN) {
  TempDir dir;
  std::string body;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (float v : {1.f, 2.f, 3.f, nan, nan, nan, 4.f, 5.f, 6.f, 7.f, 8.f, 9.f}) append<float>(body, v);
  test::write_bytes(dir / "organised.pcd", header("x y z", "4 4 4", "F F F", 2, 2, "binary") + body);
  const Scan read = read_pcd(dir / "organised.pcd");
  ASSERT_EQ(read.size(), 4u);
  EXPECT_TRUE(std::isnan(read[1].x));
  EXPECT_EQ(read[3].z, 9.f);
}

TEST(Pcd, RealPclFilesReadTheirHeadersCountIgnoringTrailingBytes) {
  const auto dir = std::filesystem::path(GLIDR_SHARED_DIR) / "data" / "pcd-kitti-raw";
  for (const char* name : {"000000000.pcd", "000000001.pcd"}) {
    const std::string file = read_file(dir / name);
    const std::size_t body = file.find("DATA binary\n") + 12;
    const std::size_t points_at = file.find("\nPOINTS ") + 8;
    const std::size_t points = std::stoul(file.substr(points_at));
    EXPECT_GT(file.size() - body, points * 16) << name << " has no trailing bytes: the test data changed";
    const Scan scan = read_pcd(dir / name);
    ASSERT_EQ(scan.size(), points) << name;
    // The oracle: the body read as KITTI's 16-byte records.
    EXPECT_EQ(std::memcmp(scan.data(), file.data() + body, points * 16), 0) << name;
    double max_range = 0;
    for (const auto& p : scan)
      max_range = std::max(max_range, std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z));
    EXPECT_GT(max_range, 30.0) << name;
    EXPECT_LT(max_range, 130.0) << name;  // an HDL-64E's reach: the bytes are points, not garbage
  }
  EXPECT_EQ(read_pcd(dir / "000000000.pcd").size(), 119978u);
}

TEST(Pcd, ReadScanTakesBinOrPcdAndSequencesOfPcd) {
  TempDir dir;
  std::filesystem::create_directories(dir / "seq" / "velodyne");
  write_pcd(dir / "seq" / "velodyne" / "000000.pcd", kCloud);
  write_pcd(dir / "seq" / "velodyne" / "000001.pcd", kCloud);
  write_bin(dir / "a.bin", kCloud);
  expect_cloud(read_scan(dir / "a.bin"), kCloud);
  const auto seq = open_sequence(dir / "seq");
  ASSERT_EQ(seq.frames(), 2u);
  expect_cloud(read_scan(seq.scans[1]), kCloud);
  EXPECT_ERROR_MENTIONS(read_scan(dir / "a.ply"), "a.ply", "unknown scan type");
}

TEST(Pcd, BadFilesAreRefusedNamingTheFileAndTheProblem) {
  TempDir dir;
  const MixedCloud m = mixed_cloud();
  const std::string binary = header(kMixedFields, kMixedSizes, kMixedTypes, 4, 1, "binary");
  auto refused = [&](const std::string& name, const std::string& bytes, const std::string& problem) {
    test::write_bytes(dir / name, bytes);
    EXPECT_ERROR_MENTIONS(read_pcd(dir / name), name, problem);
  };
  EXPECT_ERROR_MENTIONS(read_pcd(dir / "missing.pcd"), "missing.pcd", "no such file");
  refused("truncated.pcd", binary + m.point_major.substr(0, m.point_major.size() - 1), "truncated");
  refused("no-data.pcd", binary.substr(0, binary.find("DATA")), "no DATA line");
  refused("ascii-short.pcd", header("x y z", "4 4 4", "F F F", 2, 1, "ascii") + "1 2 3\n", "truncated");
  refused("ascii-few.pcd", header("x y z", "4 4 4", "F F F", 1, 1, "ascii") + "1 2\n", "fewer than 3 numbers");
  refused("no-xyz.pcd", header("a b c", "4 4 4", "F F F", 1, 1, "binary") + std::string(12, '\0'), "no x, y, z");
  refused("int-x.pcd", header("x y z", "4 4 4", "I F F", 1, 1, "binary") + std::string(12, '\0'), "one float");
  refused("apart.pcd", header("x a y z", "4 4 4 4", "F F F F", 1, 1, "binary") + std::string(16, '\0'), "consecutive");
  refused("sizes.pcd", header("x y z", "4 4", "F F F", 1, 1, "binary"), "3 FIELDS but 2 SIZE");
  refused("type.pcd", header("x y z", "4 4 4", "F F Q", 1, 1, "binary"), "TYPE 'Q'");
  refused("size.pcd", header("x y z", "4 4 3", "F F F", 1, 1, "binary"), "SIZE 3");
  refused("data.pcd", header("x y z", "4 4 4", "F F F", 1, 1, "lzma"), "DATA must be");
  refused("word.pcd", "VERSION 0.7\nFLIELDS x y z\nDATA ascii\n", "unknown header line");
  refused("count.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n",
          "not WIDTH x HEIGHT");
  refused("width.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -3\nDATA ascii\n", "not a count");
  refused("huge.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000000\nHEIGHT 1\nDATA binary\n", "more than");
  const std::string compressed = header(kMixedFields, kMixedSizes, kMixedTypes, 4, 1, "binary_compressed");
  std::string body = compressed_body(m.field_major);
  refused("cut.pcd", compressed + body.substr(0, body.size() - 3), "truncated");
  std::string wrong_size = body;
  wrong_size[4] = char(wrong_size[4] + 1);
  refused("unpacked.pcd", compressed + wrong_size, "not the");
  std::string bad_reference;
  append<std::uint32_t>(bad_reference, 3);
  append<std::uint32_t>(bad_reference, std::uint32_t(m.field_major.size()));
  bad_reference += std::string{char(1 << 5), char(200), char(0)};  // 200 bytes back at the start
  refused("corrupt.pcd", compressed + bad_reference, "corrupt");
  // 5 compressed bytes cannot hold 60 million points: refused before 720 MB are allocated for them.
  std::string tiny;
  append<std::uint32_t>(tiny, 5);
  append<std::uint32_t>(tiny, 60000000u * 12);
  refused("claims.pcd",
          header("x y z", "4 4 4", "F F F", 60000000, 1, "binary_compressed") + tiny + std::string(5, '\0'),
          "cannot unpack");
  std::string many = "FIELDS";
  for (int i = 0; i < 9000; ++i) many += " f" + std::to_string(i);
  many += "\nSIZE";
  for (int i = 0; i < 9000; ++i) many += " 8";
  many += "\nTYPE";
  for (int i = 0; i < 9000; ++i) many += " F";
  refused("wide.pcd", many + "\nWIDTH 1\nDATA binary\n", "point of over 65536 bytes");
}

}  // namespace
}  // namespace glidr::data
