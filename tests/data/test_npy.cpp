// NumPy .npy: files whose bytes the test writes by hand, round trips, hostile headers.
#include <cstring>

#include "data/npy.hpp"
#include "data/pair_dataset.hpp"
#include "test_util.hpp"

namespace glidr::data {
namespace {

using test::TempDir;

/// A version-1 .npy file as NumPy writes it: magic, version, header length, header, data.
std::string npy_v1(const std::string& dict, const std::string& data) {
  std::string header = dict;
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string bytes("\x93NUMPY\x01\x00", 8);
  bytes += char(header.size() & 0xFF);
  bytes += char(header.size() >> 8);
  return bytes + header + data;
}

template <class T>
std::string raw(std::initializer_list<T> values) {
  std::string bytes;
  for (T v : values) bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
  return bytes;
}

// Found by fuzz_npy: an empty float32 array has no buffer to copy from.
TEST(Npy, AnEmptyArrayConvertsToNoFloats) {
  TempDir dir;
  write_npy(dir / "empty.npy", {0, 3}, std::vector<float>{});
  const auto array = read_npy(dir / "empty.npy");
  EXPECT_EQ(array.shape, (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(array.to_float32().empty());
}

TEST(Npy, ReadsAHandWrittenFloat32File) {
  TempDir dir;
  test::write_bytes(dir / "a.npy", npy_v1("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                                          raw<float>({1, 2, 3, 4, 5, 6})));
  const auto a = read_npy(dir / "a.npy");
  EXPECT_EQ(a.dtype, DType::Float32);
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a.to_float32(), (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(Npy, FortranOrderIsReturnedInCOrder) {
  TempDir dir;
  // The 2 x 3 array [[1, 2, 3], [4, 5, 6]] stored column by column.
  test::write_bytes(dir / "f.npy", npy_v1("{'descr': '<i4', 'fortran_order': True, 'shape': (2, 3), }",
                                          raw<std::int32_t>({1, 4, 2, 5, 3, 6})));
  EXPECT_EQ(read_npy(dir / "f.npy").to_float32(), (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(Npy, ReadsVersion2HeadersAndEveryDtype) {
  TempDir dir;
  const std::string dict = "{'descr': '|u1', 'fortran_order': False, 'shape': (4,), }";
  std::string header = dict + std::string((64 - (12 + dict.size() + 1) % 64) % 64, ' ') + "\n";
  std::string bytes("\x93NUMPY\x02\x00", 8);
  for (int b = 0; b < 4; ++b) bytes += char((header.size() >> (8 * b)) & 0xFF);
  test::write_bytes(dir / "v2.npy", bytes + header + std::string("\x01\x02\x03\xff", 4));
  const auto a = read_npy(dir / "v2.npy");
  EXPECT_EQ(a.dtype, DType::UInt8);
  EXPECT_EQ(a.to_float32(), (std::vector<float>{1, 2, 3, 255}));
  EXPECT_EQ(a.shape_string(), "(4,)");

  test::write_bytes(dir / "d.npy",
                    npy_v1("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }", raw<double>({0.5, -2.0})));
  EXPECT_EQ(read_npy(dir / "d.npy").to_float32(), (std::vector<float>{0.5f, -2.f}));
  test::write_bytes(dir / "u.npy", npy_v1("{'descr': '<u4', 'fortran_order': False, 'shape': (1,), }",
                                          raw<std::uint32_t>({4000000000u})));
  EXPECT_EQ(read_npy(dir / "u.npy").dtype, DType::UInt32);
}

TEST(Npy, RoundTripsEveryDtypeInBothOrders) {
  TempDir dir;
  const std::vector<std::size_t> shape = {2, 3, 4};
  std::vector<std::int32_t> values(24);
  for (int i = 0; i < 24; ++i) values[std::size_t(i)] = i * 7 - 50;
  for (bool fortran : {false, true}) {
    write_npy(dir / "i.npy", shape, values, fortran);
    const auto back = read_npy(dir / "i.npy");
    ASSERT_EQ(back.shape, shape);
    std::vector<std::int32_t> got(24);
    std::memcpy(got.data(), back.bytes.data(), 96);
    EXPECT_EQ(got, values) << "fortran=" << fortran;
  }
  write_npy(dir / "f.npy", {3}, std::vector<float>{1.5f, 2.5f, 3.5f});
  write_npy(dir / "d.npy", {1}, std::vector<double>{1e300});
  write_npy(dir / "b.npy", {2}, std::vector<std::uint8_t>{7, 9});
  write_npy(dir / "u.npy", {2}, std::vector<std::uint32_t>{1, 2});
  EXPECT_EQ(read_npy(dir / "f.npy").to_float32()[2], 3.5f);
  EXPECT_EQ(read_npy(dir / "d.npy").dtype, DType::Float64);
  EXPECT_EQ(read_npy(dir / "b.npy").to_float32()[1], 9.f);
  EXPECT_EQ(read_npy(dir / "u.npy").dtype, DType::UInt32);
  // The header pads the data to a 64-byte boundary, as NumPy requires.
  EXPECT_EQ((std::filesystem::file_size(dir / "f.npy") - 12) % 64, 0u);
}

TEST(Npy, RefusesBadFilesNamingThemAndTheProblem) {
  TempDir dir;
  test::write_bytes(dir / "magic.npy", "PK\x03\x04 not numpy at all");
  EXPECT_ERROR_MENTIONS(read_npy(dir / "magic.npy"), "magic.npy", "bad magic");
  test::write_bytes(dir / "be.npy", npy_v1("{'descr': '>f4', 'fortran_order': False, 'shape': (1,), }", "abcd"));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "be.npy"), "be.npy", "unsupported npy dtype '>f4'");
  test::write_bytes(dir / "i8.npy",
                    npy_v1("{'descr': '<i8', 'fortran_order': False, 'shape': (1,), }", std::string(8, '\0')));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "i8.npy"), "unsupported npy dtype '<i8'");
  test::write_bytes(dir / "short.npy",
                    npy_v1("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", raw<float>({1, 2})));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "short.npy"), "short.npy", "8 bytes", "needs 12");
  test::write_bytes(dir / "shape.npy", npy_v1("{'descr': '<f4', 'fortran_order': False, 'shape': (3, x), }", ""));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "shape.npy"), "malformed npy shape");
  test::write_bytes(dir / "nodescr.npy", npy_v1("{'fortran_order': False, 'shape': (1,), }", "abcd"));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "nodescr.npy"), "no 'descr'");
  test::write_bytes(dir / "cut.npy", std::string("\x93NUMPY\x01\x00\xff\x00{'descr'", 18));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "cut.npy"), "truncated npy header");
}

TEST(Npy, AHugeClaimedShapeIsRefusedBeforeAllocation) {
  TempDir dir;
  test::write_bytes(dir / "huge.npy",
                    npy_v1("{'descr': '<f4', 'fortran_order': False, 'shape': (100000, 100000, 100000), }", "abcd"));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "huge.npy"), "huge.npy", "needs");
  test::write_bytes(
      dir / "overflow.npy",
      npy_v1("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999, 99999999999, 99999999999), }", ""));
  EXPECT_ERROR_MENTIONS(read_npy(dir / "overflow.npy"), "overflows");
  // A header whose shape the (sparse) file really holds, but more than this machine's memory.
  const std::string header = npy_v1("{'descr': '<f4', 'fortran_order': False, 'shape': (4096, 1048576, 16), }", "");
  test::write_bytes(dir / "memory.npy", header);
  std::filesystem::resize_file(dir / "memory.npy", header.size() + (std::uintmax_t(1) << 38));  // 256 GiB
  EXPECT_ERROR_MENTIONS(read_npy(dir / "memory.npy"), "memory.npy", "more than this machine's");
}

TEST(PairDataset, LoadsTheAuthorsKittiLayout) {
  TempDir dir;
  std::filesystem::create_directories(dir / "static");
  std::filesystem::create_directories(dir / "dynamic");
  std::vector<float> xyz(2 * 3 * 4 * 8);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = float(i);
  for (int i : {0, 1, 10}) {
    write_npy(dir / ("static/" + std::to_string(i) + ".npy"), {2, 3, 4, 8}, xyz);
    write_npy(dir / ("dynamic/" + std::to_string(i) + ".npy"), {2, 3, 4, 8}, xyz);
  }
  const auto dataset = open_pair_dataset(dir.path());
  EXPECT_EQ(dataset.layout, PairLayout::KittiXyz);
  ASSERT_EQ(dataset.files.size(), 3u);
  EXPECT_EQ(dataset.files[2].dynamic.filename(), "10.npy");  // numeric, not lexicographic order
  const auto pairs = load_pair_file(dataset.files[0], dataset.layout);
  EXPECT_EQ(pairs.count, 2);
  EXPECT_EQ(pairs.height, 4);
  EXPECT_EQ(pairs.width, 8);
  EXPECT_EQ(pairs.static_xyz, xyz);

  write_npy(dir / "static/1.npy", {1, 3, 4, 8}, std::vector<float>(96));
  EXPECT_ERROR_MENTIONS(load_pair_file(dataset.files[1], dataset.layout), "1.npy", "shape differs");
  write_npy(dir / "dynamic/2.npy", {1, 3, 4, 8}, std::vector<float>(96));
  EXPECT_ERROR_MENTIONS(open_pair_dataset(dir.path()), "2.npy", "no static twin");
}

TEST(PairDataset, NumbersAreTheirValuesLeadingZerosAside) {
  // 0000000001 is pair 1 (ten digits, one number); 1 and 01 in one folder are two files of one
  // number; a number of ten significant digits is beyond what the files may hold.
  TempDir dir;
  const std::vector<float> xyz(3 * 4 * 8, 1.f);
  for (const char* name : {"d0000000001.npy", "s0000000001.npy", "d7.npy", "s7.npy"})
    write_npy(dir / name, {1, 2, 4, 8}, xyz);
  const auto dataset = open_pair_dataset(dir.path());
  ASSERT_EQ(dataset.files.size(), 2u);
  EXPECT_EQ(dataset.files[0].dynamic.filename(), "d0000000001.npy");  // 1 before 7
  write_npy(dir / "d01.npy", {1, 2, 4, 8}, xyz);
  EXPECT_ERROR_MENTIONS(open_pair_dataset(dir.path()), "has the same number as");
  std::filesystem::remove(dir / "d01.npy");
  write_npy(dir / "d1234567890.npy", {1, 2, 4, 8}, xyz);
  EXPECT_ERROR_MENTIONS(open_pair_dataset(dir.path()), "d1234567890.npy", "more than 9 digits");
}

TEST(PairDataset, ConvertsThePolarCarlaLayoutToXyz) {
  TempDir dir;
  const int h = 2, w = 5;
  std::vector<float> polar(2 * h * w);
  for (int p = 0; p < h * w; ++p) {
    polar[std::size_t(p)] = 10.f;           // horizontal range
    polar[std::size_t(h * w + p)] = -1.5f;  // z
  }
  write_npy(dir / "d0.npy", {1, 2, std::size_t(h), std::size_t(w)}, polar);
  write_npy(dir / "s0.npy", {1, 2, std::size_t(h), std::size_t(w)}, polar);
  const auto dataset = open_pair_dataset(dir.path());
  EXPECT_EQ(dataset.layout, PairLayout::Polar);
  const auto pairs = load_pair_file(dataset.files[0], dataset.layout);
  // Column j has azimuth 2 pi j / (W - 1): column 1 is at 90 degrees, column 2 at 180.
  const auto at = [&](int c, int row, int col) { return pairs.dynamic_xyz[std::size_t(c * h * w + row * w + col)]; };
  EXPECT_NEAR(at(0, 0, 0), 10.f, 1e-5);
  EXPECT_NEAR(at(1, 0, 1), 10.f, 1e-5);
  EXPECT_NEAR(at(0, 1, 2), -10.f, 1e-5);
  EXPECT_NEAR(at(2, 1, 3), -1.5f, 1e-6);

  write_npy(dir / "d0.npy", {1, 3, std::size_t(h), std::size_t(w)}, std::vector<float>(3 * h * w));
  EXPECT_ERROR_MENTIONS(load_pair_file(dataset.files[0], dataset.layout), "d0.npy", "(N, 2, H, W)");
}

}  // namespace
}  // namespace glidr::data
