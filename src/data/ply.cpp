#include "data/ply.hpp"

#include <cstring>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace glidr::data {

void write_ply(const std::filesystem::path& path, const Scan& points, const PlyOptions& options) {
  if (options.labels && options.labels->size() != points.size()) fail(path, "PLY labels do not match the points");
  if (options.colours && options.colours->size() != points.size()) fail(path, "PLY colours do not match the points");
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\ncomment written by glidr\n"
         << "element vertex " << points.size() << "\n"
         << "property float x\nproperty float y\nproperty float z\n";
  if (options.intensity) header << "property float intensity\n";
  if (options.labels) header << "property uint label\n";
  if (options.colours) header << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header << "end_header\n";

  const std::size_t stride = 12 + (options.intensity ? 4 : 0) + (options.labels ? 4 : 0) + (options.colours ? 3 : 0);
  std::vector<std::uint8_t> body(points.size() * stride);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* out = body.data() + i * stride;
    std::memcpy(out, &points[i], 12);
    out += 12;
    if (options.intensity) {
      std::memcpy(out, &points[i].intensity, 4);
      out += 4;
    }
    if (options.labels) {
      std::memcpy(out, &(*options.labels)[i], 4);
      out += 4;
    }
    if (options.colours) std::memcpy(out, (*options.colours)[i].data(), 3);
  }
  AtomicFile file(path);
  file.write(header.str());
  file.write(body.data(), body.size());
  file.commit();
}

namespace {
std::size_t ply_type_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}
}  // namespace

Scan read_ply(const std::filesystem::path& path) {
  const std::string file = read_file(path);
  const std::size_t end = file.find("end_header\n");
  if (file.rfind("ply\n", 0) != 0 || end == std::string::npos) fail(path, "not a PLY file");
  std::istringstream header(file.substr(0, end));
  std::string line;
  std::size_t vertices = 0, stride = 0;
  long x_at = -1, y_at = -1, z_at = -1, intensity_at = -1;
  bool in_vertex = false, binary_le = false;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string word, type, name;
    words >> word;
    if (word == "format") {
      words >> type;
      binary_le = type == "binary_little_endian";
    } else if (word == "element") {
      words >> name >> vertices;
      in_vertex = name == "vertex";
      if (!in_vertex && stride == 0) fail(path, "PLY vertex element must come first");
    } else if (word == "property" && in_vertex) {
      words >> type >> name;
      const std::size_t size = ply_type_size(type);
      if (size == 0) fail(path, "unsupported PLY property type '" + type + "'");
      if (name == "x") {
        if (type != "float" && type != "float32") fail(path, "PLY x must be float");
        x_at = long(stride);
      }
      if (name == "y" && (type == "float" || type == "float32")) y_at = long(stride);
      if (name == "z" && (type == "float" || type == "float32")) z_at = long(stride);
      if (name == "intensity" && (type == "float" || type == "float32")) intensity_at = long(stride);
      stride += size;
    }
  }
  if (!binary_le) fail(path, "only binary_little_endian PLY is supported");
  // x, y, z must be consecutive floats (12 bytes copied at once), within each vertex's bytes.
  if (x_at < 0 || y_at != x_at + 4 || z_at != x_at + 8) fail(path, "PLY has no consecutive float x, y, z");
  const std::size_t body = end + std::strlen("end_header\n");
  if (stride == 0 || vertices > (file.size() - body) / stride) fail(path, "PLY body is truncated");
  Scan points(vertices);
  for (std::size_t i = 0; i < vertices; ++i) {
    const char* in = file.data() + body + i * stride;
    std::memcpy(&points[i], in + x_at, 12);
    points[i].intensity = 0.f;
    if (intensity_at >= 0) std::memcpy(&points[i].intensity, in + intensity_at, 4);
  }
  return points;
}

}  // namespace glidr::data
