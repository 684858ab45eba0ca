#include "data/pcd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "data/kitti.hpp"

namespace glidr::data {
namespace {

// As read_bin: a cloud that claims more points than any LiDAR scan holds is refused before
// anything is allocated for it.
constexpr std::size_t kMaxPoints = std::size_t(1) << 26;
constexpr std::size_t kMaxPointBytes = 1 << 16;  // a point of fields and padding: PCL's are under 100
// LZF's densest code, a 3-byte back-reference, gives 264 bytes: a compressed body can unpack to
// at most 88 times its size.
constexpr std::uint64_t kMaxLzfRatio = 88;

struct Field {
  std::string name;
  std::size_t size = 0;  // bytes of one value
  char type = 0;         // 'F', 'I' or 'U'
  std::size_t count = 1;
  std::size_t offset = 0;  // within a binary point
};

struct Header {
  std::vector<Field> fields;
  std::size_t width = 0, height = 0, points = 0;
  std::string data;      // ascii, binary or binary_compressed
  std::size_t body = 0;  // offset of the body in the file
  std::size_t point_bytes = 0;
};

std::size_t parse_count(const std::filesystem::path& path, const std::string& key, const std::string& word) {
  if (word.empty() || word.find_first_not_of("0123456789") != std::string::npos || word.size() > 12) {
    fail(path, "PCD " + key + " '" + word + "' is not a count");
  }
  return std::stoull(word);
}

Header parse_header(const std::filesystem::path& path, const std::string& file) {
  Header h;
  std::vector<std::string> sizes, types, counts;
  bool has_points = false, has_width = false, has_height = false;
  std::size_t at = 0;
  while (h.data.empty()) {
    const std::size_t end = file.find('\n', at);
    if (end == std::string::npos) fail(path, "not a PCD file (no DATA line ends its header)");
    std::string line = file.substr(at, end - at);
    at = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key, word;
    words >> key;
    std::vector<std::string> values;
    while (words >> word) values.push_back(word);
    if (key == "VERSION") continue;
    if (key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      for (const auto& v : values) h.fields.push_back({v});
    } else if (key == "SIZE") {
      sizes = values;
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      counts = values;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (values.size() != 1) fail(path, "PCD " + key + " needs one value");
      const std::size_t n = parse_count(path, key, values[0]);
      (key == "WIDTH" ? h.width : key == "HEIGHT" ? h.height : h.points) = n;
      (key == "WIDTH" ? has_width : key == "HEIGHT" ? has_height : has_points) = true;
    } else if (key == "DATA") {
      if (values.size() != 1 || (values[0] != "ascii" && values[0] != "binary" && values[0] != "binary_compressed")) {
        fail(path, "PCD DATA must be ascii, binary or binary_compressed");
      }
      h.data = values[0];
    } else {
      fail(path, "not a PCD file (unknown header line '" + line.substr(0, 40) + "')");
    }
  }
  h.body = at;
  if (h.fields.empty()) fail(path, "PCD header has no FIELDS");
  if (sizes.size() != h.fields.size() || types.size() != h.fields.size()) {
    fail(path, "PCD header has " + std::to_string(h.fields.size()) + " FIELDS but " + std::to_string(sizes.size()) +
                   " SIZE and " + std::to_string(types.size()) + " TYPE entries");
  }
  if (!counts.empty() && counts.size() != h.fields.size()) {
    fail(path, "PCD header has " + std::to_string(h.fields.size()) + " FIELDS but " + std::to_string(counts.size()) +
                   " COUNT entries");
  }
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    Field& f = h.fields[i];
    f.size = parse_count(path, "SIZE", sizes[i]);
    if (types[i].size() != 1 || std::string("FIU").find(types[i][0]) == std::string::npos) {
      fail(path, "PCD TYPE '" + types[i] + "' of field " + f.name + " is not F, I or U");
    }
    f.type = types[i][0];
    const bool size_ok =
        f.type == 'F' ? (f.size == 4 || f.size == 8) : (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
    if (!size_ok) fail(path, "PCD field " + f.name + " has TYPE " + types[i] + " with SIZE " + sizes[i]);
    if (!counts.empty()) f.count = parse_count(path, "COUNT", counts[i]);
    if (f.count == 0 || f.count > 1024) fail(path, "PCD field " + f.name + " has COUNT " + std::to_string(f.count));
    f.offset = h.point_bytes;
    h.point_bytes += f.size * f.count;
    if (h.point_bytes > kMaxPointBytes) fail(path, "PCD point of over " + std::to_string(kMaxPointBytes) + " bytes");
  }
  if (!has_width) fail(path, "PCD header has no WIDTH");
  if (!has_height) h.height = 1;
  if (!has_points) h.points = h.width * h.height;
  for (std::size_t n : {h.width, h.height, h.points}) {
    if (n > kMaxPoints || (h.width > 0 && h.height > kMaxPoints / h.width)) {
      fail(path, "PCD of " + std::to_string(std::max({h.width, h.height, h.points})) + " points is more than the " +
                     std::to_string(kMaxPoints) + " this reader accepts");
    }
  }
  if (h.width * h.height != h.points) {
    fail(path, "PCD POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT (" + std::to_string(h.width) + " x " +
                   std::to_string(h.height) + ")");
  }
  return h;
}

const Field* find_field(const Header& h, const std::string& name) {
  for (const auto& f : h.fields)
    if (f.name == name) return &f;
  return nullptr;
}

/// A value of `field` at `bytes` (little-endian, as PCL writes on every platform it runs on).
double value_at(const Field& field, const std::uint8_t* bytes) {
  switch (field.type) {
    case 'F':
      if (field.size == 4) {
        float v;
        std::memcpy(&v, bytes, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, bytes, 8);
        return v;
      }
    case 'U': {
      std::uint64_t v = 0;
      std::memcpy(&v, bytes, field.size);
      return double(v);
    }
    default: {
      std::uint64_t v = 0;
      std::memcpy(&v, bytes, field.size);
      const unsigned shift = unsigned(64 - 8 * field.size);
      return double(std::int64_t(v << shift) >> shift);  // sign-extended
    }
  }
}

/// LZF (Marc Lehmann's format, as PCL's binary_compressed uses it): a control byte below 32
/// copies the next ctrl + 1 bytes; otherwise its top 3 bits (7: plus the next byte) + 2 bytes are
/// copied from ((ctrl & 31) << 8 | next byte) + 1 bytes back in the output. Returns false on any
/// reference outside the data or an output of another size than `out`.
bool lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::vector<std::uint8_t>& out) {
  std::size_t i = 0, o = 0;
  while (i < in_size) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (len > in_size - i || len > out.size() - o) return false;
      std::memcpy(out.data() + o, in + i, len);
      i += len;
      o += len;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (i >= in_size) return false;
      len += in[i++];
    }
    len += 2;
    if (i >= in_size) return false;
    const std::size_t back = ((std::size_t(ctrl & 31) << 8) | in[i++]) + 1;
    if (back > o || len > out.size() - o) return false;
    for (std::size_t k = 0; k < len; ++k, ++o) out[o] = out[o - back];  // may overlap itself
  }
  return o == out.size();
}

Scan from_ascii(const std::filesystem::path& path, const std::string& file, const Header& h, const Field& x,
                const Field* intensity) {
  std::vector<std::size_t> first(h.fields.size());  // index of each field's first value in a line
  std::size_t values = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    first[i] = values;
    values += h.fields[i].count;
  }
  const std::size_t x_at = first[std::size_t(&x - h.fields.data())];
  const long intensity_at = intensity ? long(first[std::size_t(intensity - h.fields.data())]) : -1;
  Scan points;
  points.reserve(std::min(h.points, (file.size() - h.body) / 6));  // a point is at least "0 0 0\n"
  std::size_t at = h.body;
  std::vector<double> row(values);
  while (points.size() < h.points) {
    if (at >= file.size())
      fail(path,
           "PCD body is truncated: " + std::to_string(points.size()) + " of " + std::to_string(h.points) + " points");
    std::size_t end = file.find('\n', at);
    if (end == std::string::npos) end = file.size();
    const std::string line = file.substr(at, end - at);
    at = end + 1;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const char* c = line.c_str();
    for (std::size_t v = 0; v < values; ++v) {
      char* next = nullptr;
      row[v] = std::strtod(c, &next);
      if (next == c)
        fail(path,
             "PCD point " + std::to_string(points.size()) + " has fewer than " + std::to_string(values) + " numbers");
      c = next;
    }
    points.push_back({float(row[x_at]), float(row[x_at + 1]), float(row[x_at + 2]),
                      intensity_at < 0 ? 0.f : float(row[std::size_t(intensity_at)])});
  }
  return points;
}

}  // namespace

Scan read_pcd(const std::filesystem::path& path) {
  const std::string file = read_file(path);
  const Header h = parse_header(path, file);
  const Field* fx = find_field(h, "x");
  const Field* fy = find_field(h, "y");
  const Field* fz = find_field(h, "z");
  if (!fx || !fy || !fz) fail(path, "PCD has no x, y, z fields");
  for (const Field* f : {fx, fy, fz}) {
    if (f->type != 'F' || f->count != 1 || f->size != fx->size)
      fail(path, "PCD x, y, z must be one float each, of one size");
  }
  if (fy != fx + 1 || fz != fx + 2) fail(path, "PCD x, y, z must be consecutive fields");
  const Field* fi = find_field(h, "intensity");
  if (fi && fi->count != 1) fail(path, "PCD intensity must be one value a point");
  if (h.data == "ascii") return from_ascii(path, file, h, *fx, fi);

  const std::size_t n = h.points;  // at most kMaxPoints of at most kMaxPointBytes: no overflow
  const std::size_t bytes = n * h.point_bytes;
  const std::uint8_t* body = reinterpret_cast<const std::uint8_t*>(file.data()) + h.body;
  const std::size_t available = file.size() - h.body;
  if (h.data == "binary") {
    if (bytes > available) {
      fail(path, "PCD body is truncated: " + std::to_string(available) + " bytes for " + std::to_string(n) +
                     " points of " + std::to_string(h.point_bytes) + " bytes");
    }
    Scan points(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* p = body + i * h.point_bytes;
      points[i] = {float(value_at(*fx, p + fx->offset)), float(value_at(*fy, p + fy->offset)),
                   float(value_at(*fz, p + fz->offset)), fi ? float(value_at(*fi, p + fi->offset)) : 0.f};
    }
    return points;
  }
  // binary_compressed: field-major, each field's values for every point one after another.
  if (available < 8) fail(path, "PCD compressed body is truncated (no sizes)");
  std::uint32_t compressed = 0, uncompressed = 0;
  std::memcpy(&compressed, body, 4);
  std::memcpy(&uncompressed, body + 4, 4);
  if (uncompressed != bytes) {
    fail(path, "PCD compressed body holds " + std::to_string(uncompressed) + " bytes, not the " +
                   std::to_string(bytes) + " of " + std::to_string(n) + " points");
  }
  if (compressed > available - 8)
    fail(path, "PCD compressed body is truncated: " + std::to_string(available - 8) + " of " +
                   std::to_string(compressed) + " bytes");
  if (bytes > compressed * kMaxLzfRatio)
    fail(path, "PCD compressed body is corrupt (" + std::to_string(compressed) + " bytes cannot unpack to " +
                   std::to_string(bytes) + ")");
  std::vector<std::uint8_t> raw(bytes);
  if (!lzf_decompress(body + 8, compressed, raw)) fail(path, "PCD compressed body is corrupt (bad LZF data)");
  auto column = [&](const Field& f, std::size_t i) { return value_at(f, raw.data() + f.offset * n + i * f.size); };
  Scan points(n);
  for (std::size_t i = 0; i < n; ++i) {
    points[i] = {float(column(*fx, i)), float(column(*fy, i)), float(column(*fz, i)), fi ? float(column(*fi, i)) : 0.f};
  }
  return points;
}

void write_pcd(const std::filesystem::path& path, const Scan& points) {
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format (written by glidr)\nVERSION 0.7\n"
         << "FIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
         << "WIDTH " << points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
         << "POINTS " << points.size() << "\nDATA binary\n";
  AtomicFile file(path);
  file.write(header.str());
  file.write(points.data(), points.size() * sizeof(PointXYZI));
  file.commit();
}

bool is_scan_extension(const std::filesystem::path& extension) { return extension == ".bin" || extension == ".pcd"; }

Scan read_scan(const std::filesystem::path& path) {
  if (path.extension() == ".bin") return read_bin(path);
  if (path.extension() == ".pcd") return read_pcd(path);
  fail(path, "unknown scan type (expected .bin or .pcd)");
}

}  // namespace glidr::data
