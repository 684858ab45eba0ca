#pragma once
// NumPy .npy files (format versions 1, 2 and 3). Supported dtypes: float32, float64, uint8,
// int32, uint32, little endian; C and Fortran order. Arrays are held in C order after reading.
// The header is validated against the file size before anything is allocated, so a header
// that claims a huge shape is refused at once.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace glidr::data {

enum class DType { Float32, Float64, UInt8, Int32, UInt32 };

std::size_t dtype_size(DType dtype);
/// NumPy's name ("float32", ...).
std::string dtype_name(DType dtype);
/// The .npy descr string ("<f4", ...).
std::string dtype_descr(DType dtype);

template <class T>
constexpr DType dtype_of();
template <>
constexpr DType dtype_of<float>() {
  return DType::Float32;
}
template <>
constexpr DType dtype_of<double>() {
  return DType::Float64;
}
template <>
constexpr DType dtype_of<std::uint8_t>() {
  return DType::UInt8;
}
template <>
constexpr DType dtype_of<std::int32_t>() {
  return DType::Int32;
}
template <>
constexpr DType dtype_of<std::uint32_t>() {
  return DType::UInt32;
}

struct NpyArray {
  DType dtype = DType::Float32;
  std::vector<std::size_t> shape;
  std::vector<std::uint8_t> bytes;  // C order, little endian

  std::size_t size() const;          // number of elements
  std::string shape_string() const;  // "(3, 64, 1024)"
  /// Every element converted to float (C order).
  std::vector<float> to_float32() const;
};

/// Reads `path`. Fails (naming the file) on bad magic, an unsupported version or dtype, a
/// malformed header, or a data size that disagrees with the shape.
NpyArray read_npy(const std::filesystem::path& path);

/// Writes C-order `data` of `shape` atomically. With `fortran_order` the file stores the same
/// array in Fortran order (the bytes are transposed on the way out).
void write_npy(const std::filesystem::path& path, DType dtype, const std::vector<std::size_t>& shape, const void* data,
               bool fortran_order = false);

template <class T>
void write_npy(const std::filesystem::path& path, const std::vector<std::size_t>& shape, const std::vector<T>& data,
               bool fortran_order = false) {
  write_npy(path, dtype_of<T>(), shape, data.data(), fortran_order);
}

}  // namespace glidr::data
