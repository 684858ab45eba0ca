#include "data/npy.hpp"

#include <unistd.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace glidr::data {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicSize = 6;
constexpr std::size_t kMaxHeaderBytes = 1 << 20;

struct DTypeInfo {
  DType dtype;
  const char* descr;
  const char* name;
  std::size_t size;
};
constexpr DTypeInfo kDTypes[] = {
    {DType::Float32, "<f4", "float32", 4}, {DType::Float64, "<f8", "float64", 8}, {DType::UInt8, "|u1", "uint8", 1},
    {DType::Int32, "<i4", "int32", 4},     {DType::UInt32, "<u4", "uint32", 4},
};

const DTypeInfo& info(DType dtype) {
  for (const auto& d : kDTypes)
    if (d.dtype == dtype) return d;
  throw Error("npy: unknown dtype");
}

/// Returns the text of the value of 'key' in the header dict (up to the next top-level comma).
std::string dict_value(const std::filesystem::path& path, const std::string& header, const std::string& key) {
  std::size_t at = header.find("'" + key + "'");
  if (at == std::string::npos) at = header.find("\"" + key + "\"");
  if (at == std::string::npos) fail(path, "npy header has no '" + key + "'");
  at = header.find(':', at);
  if (at == std::string::npos) fail(path, "malformed npy header near '" + key + "'");
  ++at;
  while (at < header.size() && header[at] == ' ') ++at;
  std::size_t end = at;
  int depth = 0;
  for (; end < header.size(); ++end) {
    const char c = header[end];
    if (c == '(' || c == '[') ++depth;
    if (c == ')' || c == ']') --depth;
    if ((c == ',' || c == '}') && depth <= 0) break;
  }
  if (depth != 0) fail(path, "malformed npy header: unbalanced brackets");
  std::string value = header.substr(at, end - at);
  while (!value.empty() && value.back() == ' ') value.pop_back();
  return value;
}

std::vector<std::size_t> parse_shape(const std::filesystem::path& path, const std::string& text) {
  if (text.size() < 2 || text.front() != '(' || text.back() != ')') {
    fail(path, "malformed npy shape '" + text + "'");
  }
  std::vector<std::size_t> shape;
  std::size_t i = 1;
  while (i + 1 < text.size()) {
    while (i + 1 < text.size() && (text[i] == ' ' || text[i] == ',')) ++i;
    if (i + 1 >= text.size()) break;
    if (text[i] < '0' || text[i] > '9') fail(path, "malformed npy shape '" + text + "'");
    std::size_t value = 0;
    while (i + 1 < text.size() && text[i] >= '0' && text[i] <= '9') {
      if (value > (std::numeric_limits<std::size_t>::max() - 9) / 10) fail(path, "npy shape overflows");
      value = value * 10 + std::size_t(text[i] - '0');
      ++i;
    }
    shape.push_back(value);
  }
  return shape;
}

/// Element count with overflow check.
std::size_t checked_count(const std::filesystem::path& path, const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (std::size_t d : shape) {
    if (d != 0 && count > std::numeric_limits<std::size_t>::max() / d) fail(path, "npy shape overflows");
    count *= d;
  }
  return count;
}

/// Reorders `src` between C and Fortran layouts of `shape` (element size `elem`).
/// to_c = true: src is Fortran, dst is C; false: the reverse.
void transpose_layout(const std::uint8_t* src, std::uint8_t* dst, const std::vector<std::size_t>& shape,
                      std::size_t elem, bool to_c) {
  const std::size_t rank = shape.size();
  std::size_t count = 1;
  for (auto d : shape) count *= d;
  if (count == 0) return;
  std::vector<std::size_t> index(rank, 0);
  std::vector<std::size_t> fortran_stride(rank, 1);
  for (std::size_t k = 1; k < rank; ++k) fortran_stride[k] = fortran_stride[k - 1] * shape[k - 1];
  for (std::size_t c = 0; c < count; ++c) {  // c walks C order: last index fastest
    std::size_t f = 0;
    for (std::size_t k = 0; k < rank; ++k) f += index[k] * fortran_stride[k];
    if (to_c)
      std::memcpy(dst + c * elem, src + f * elem, elem);
    else
      std::memcpy(dst + f * elem, src + c * elem, elem);
    for (std::size_t k = rank; k-- > 0;) {
      if (++index[k] < shape[k]) break;
      index[k] = 0;
    }
  }
}

template <class T>
void convert_to_float(const std::uint8_t* bytes, std::size_t count, float* out) {
  for (std::size_t i = 0; i < count; ++i) {
    T value;
    std::memcpy(&value, bytes + i * sizeof(T), sizeof(T));
    out[i] = static_cast<float>(value);
  }
}

}  // namespace

std::size_t dtype_size(DType dtype) { return info(dtype).size; }
std::string dtype_name(DType dtype) { return info(dtype).name; }
std::string dtype_descr(DType dtype) { return info(dtype).descr; }

std::size_t NpyArray::size() const {
  return std::accumulate(shape.begin(), shape.end(), std::size_t{1}, std::multiplies<>());
}

std::string NpyArray::shape_string() const {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) s += ",";
  return s + ")";
}

std::vector<float> NpyArray::to_float32() const {
  std::vector<float> out(size());
  switch (dtype) {
    case DType::Float32:
      if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());  // an empty array has no buffer
      break;
    case DType::Float64:
      convert_to_float<double>(bytes.data(), out.size(), out.data());
      break;
    case DType::UInt8:
      convert_to_float<std::uint8_t>(bytes.data(), out.size(), out.data());
      break;
    case DType::Int32:
      convert_to_float<std::int32_t>(bytes.data(), out.size(), out.data());
      break;
    case DType::UInt32:
      convert_to_float<std::uint32_t>(bytes.data(), out.size(), out.data());
      break;
  }
  return out;
}

NpyArray read_npy(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail_io(path, std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
  const std::size_t file_size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (!in || ec) fail_io(path, "cannot open");
  char prefix[12] = {};
  in.read(prefix, 10);
  if (in.gcount() < 10 || std::memcmp(prefix, kMagic, kMagicSize) != 0) fail(path, "not a .npy file (bad magic)");
  const int major = static_cast<unsigned char>(prefix[6]);
  std::size_t header_len = 0, offset = 0;
  if (major == 1) {
    header_len = std::size_t(static_cast<unsigned char>(prefix[8])) | std::size_t(static_cast<unsigned char>(prefix[9]))
                                                                          << 8;
    offset = 10;
  } else if (major == 2 || major == 3) {
    in.read(prefix + 10, 2);
    if (in.gcount() < 2) fail(path, "truncated npy header");
    for (int b = 0; b < 4; ++b) header_len |= std::size_t(static_cast<unsigned char>(prefix[8 + b])) << (8 * b);
    offset = 12;
  } else {
    fail(path, "unsupported npy format version " + std::to_string(major));
  }
  if (header_len > kMaxHeaderBytes || offset + header_len > file_size) fail(path, "truncated npy header");
  std::string header(header_len, '\0');
  in.read(header.data(), std::streamsize(header_len));
  if (std::size_t(in.gcount()) != header_len) fail(path, "truncated npy header");
  offset += header_len;

  NpyArray array;
  std::string descr = dict_value(path, header, "descr");
  if (descr.size() < 2) fail(path, "malformed npy descr");
  descr = descr.substr(1, descr.size() - 2);  // strip quotes
  if (descr == "<u1" || descr == "u1") descr = "|u1";
  bool known = false;
  for (const auto& d : kDTypes) {
    if (descr == d.descr) {
      array.dtype = d.dtype;
      known = true;
    }
  }
  if (!known) {
    fail(path,
         "unsupported npy dtype '" + descr + "' (supported: float32, float64, uint8, int32, uint32, little endian)");
  }
  const std::string order = dict_value(path, header, "fortran_order");
  if (order != "True" && order != "False") fail(path, "malformed npy fortran_order '" + order + "'");
  array.shape = parse_shape(path, dict_value(path, header, "shape"));

  const std::size_t count = checked_count(path, array.shape);
  const std::size_t elem = dtype_size(array.dtype);
  if (count > std::numeric_limits<std::size_t>::max() / elem) fail(path, "npy shape overflows");
  const std::size_t expected = count * elem;
  const std::size_t available = file_size - offset;
  if (available != expected) {
    fail(path, "npy data is " + std::to_string(available) + " bytes, shape " + array.shape_string() + " of " +
                   dtype_name(array.dtype) + " needs " + std::to_string(expected));
  }
  // Resource bound: an array larger than this machine's memory is refused before the allocation.
  const std::size_t memory = std::size_t(::sysconf(_SC_PHYS_PAGES)) * std::size_t(::sysconf(_SC_PAGE_SIZE));
  if (expected > memory) {
    fail(path, "npy array of " + std::to_string(expected) + " bytes is more than this machine's " +
                   std::to_string(memory) + " bytes of memory");
  }
  array.bytes.resize(expected);
  in.read(reinterpret_cast<char*>(array.bytes.data()), std::streamsize(expected));
  if (std::size_t(in.gcount()) != expected) fail(path, "short read");
  if (order == "True" && array.shape.size() > 1) {
    std::vector<std::uint8_t> c_order(expected);
    transpose_layout(array.bytes.data(), c_order.data(), array.shape, elem, /*to_c=*/true);
    array.bytes.swap(c_order);
  }
  return array;
}

void write_npy(const std::filesystem::path& path, DType dtype, const std::vector<std::size_t>& shape, const void* data,
               bool fortran_order) {
  std::string shape_text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) shape_text += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) shape_text += ",";
  shape_text += ")";
  std::string header = "{'descr': '" + dtype_descr(dtype) +
                       "', 'fortran_order': " + (fortran_order ? "True" : "False") + ", 'shape': " + shape_text + ", }";
  // Pad with spaces so that magic + length + header + '\n' is a multiple of 64 (the format's rule).
  const bool version2 = header.size() + 1 + 10 > 65535;
  const std::size_t prefix = version2 ? 12 : 10;
  header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
  header += '\n';

  std::string preamble(kMagic, kMagicSize);
  preamble += char(version2 ? 2 : 1);
  preamble += char(0);
  const std::size_t len = header.size();
  for (std::size_t b = 0; b < (version2 ? 4u : 2u); ++b) preamble += char((len >> (8 * b)) & 0xFF);

  const std::size_t elem = dtype_size(dtype);
  const std::size_t bytes = checked_count(path, shape) * elem;
  AtomicFile file(path);
  file.write(preamble + header);
  if (fortran_order && shape.size() > 1) {
    std::vector<std::uint8_t> transposed(bytes);
    transpose_layout(static_cast<const std::uint8_t*>(data), transposed.data(), shape, elem, /*to_c=*/false);
    file.write(transposed.data(), bytes);
  } else {
    file.write(data, bytes);
  }
  file.commit();
}

}  // namespace glidr::data
