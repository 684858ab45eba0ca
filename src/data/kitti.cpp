#include "data/kitti.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace glidr::data {
namespace {

/// Opens `path` for reading and returns its size in bytes; fails clearly when it cannot.
std::FILE* open_for_read(const std::filesystem::path& path, std::size_t& size) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail_io(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) fail_io(path, "not a regular file");
  size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "cannot stat: " + ec.message());
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) fail_io(path, std::string("cannot open: ") + std::strerror(errno));
  return file;
}

/// Reads a file of fixed-size records into `out` with one fread.
template <class Record>
std::vector<Record> read_records(const std::filesystem::path& path, const char* what) {
  std::size_t size = 0;
  std::FILE* file = open_for_read(path, size);
  if (size % sizeof(Record) != 0) {
    std::fclose(file);
    fail(path, "truncated or misaligned " + std::string(what) + ": " + std::to_string(size) +
                   " bytes is not a multiple of " + std::to_string(sizeof(Record)));
  }
  // Resource bound: a file that claims more than any LiDAR scan holds is refused before the
  // allocation (a real scan has about 120,000 points; a sparse file can claim billions).
  constexpr std::size_t kMaxRecords = std::size_t(1) << 26;
  if (size / sizeof(Record) > kMaxRecords) {
    std::fclose(file);
    fail(path, std::string(what) + " of " + std::to_string(size / sizeof(Record)) + " points is more than the " +
                   std::to_string(kMaxRecords) + " this reader accepts");
  }
  std::vector<Record> records(size / sizeof(Record));
  const std::size_t read = records.empty() ? 0 : std::fread(records.data(), sizeof(Record), records.size(), file);
  std::fclose(file);
  if (read != records.size()) fail(path, "short read");
  return records;
}

template <class Record>
void write_records(const std::filesystem::path& path, const std::vector<Record>& records) {
  AtomicFile file(path);
  file.write(records.data(), records.size() * sizeof(Record));
  file.commit();
}

/// Splits text into lines, dropping trailing '\r' (files edited on Windows) and blank lines,
/// keeping 1-based line numbers for messages.
struct Line {
  int number;
  std::string text;
};
std::vector<Line> text_lines(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  std::vector<Line> lines;
  std::istringstream stream(text);
  std::string line;
  int number = 0;
  while (std::getline(stream, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    lines.push_back({number, line});
  }
  return lines;
}

/// Parses every whitespace-separated number of `text`; fails on anything else or non-finite.
std::vector<double> parse_numbers(const std::filesystem::path& path, const Line& line, const std::string& text) {
  std::vector<double> values;
  const char* cursor = text.c_str();
  while (true) {
    while (*cursor == ' ' || *cursor == '\t') ++cursor;
    if (*cursor == '\0') break;
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(cursor, &end);
    if (end == cursor || (*end != '\0' && *end != ' ' && *end != '\t')) {
      fail(path, "line " + std::to_string(line.number) + ": not a number: '" +
                     std::string(cursor, std::strcspn(cursor, " \t")) + "'");
    }
    if (!std::isfinite(value) || errno == ERANGE) {
      fail(path, "line " + std::to_string(line.number) + ": non-finite number");
    }
    values.push_back(value);
    cursor = end;
  }
  return values;
}

Eigen::Matrix<double, 3, 4> to_3x4(const std::vector<double>& v) {
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
  return m;
}

void append_3x4(std::ostringstream& out, const Eigen::Matrix<double, 3, 4>& m) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) out << (r + c > 0 ? " " : "") << m(r, c);
}

std::vector<double> numbers_exactly(const std::filesystem::path& path, const Line& line, const std::string& text,
                                    std::size_t count) {
  auto values = parse_numbers(path, line, text);
  if (values.size() != count) {
    fail(path, "line " + std::to_string(line.number) + ": expected " + std::to_string(count) + " numbers, found " +
                   std::to_string(values.size()));
  }
  return values;
}

}  // namespace

Scan read_bin(const std::filesystem::path& path) { return read_records<PointXYZI>(path, "KITTI scan"); }

void write_bin(const std::filesystem::path& path, const Scan& scan) { write_records(path, scan); }

std::vector<std::uint32_t> read_labels(const std::filesystem::path& path, long long expected_points) {
  auto labels = read_records<std::uint32_t>(path, "label file");
  if (expected_points >= 0 && static_cast<long long>(labels.size()) != expected_points) {
    fail(path, "label count " + std::to_string(labels.size()) + " does not match the scan's " +
                   std::to_string(expected_points) + " points");
  }
  return labels;
}

void write_labels(const std::filesystem::path& path, const std::vector<std::uint32_t>& labels) {
  write_records(path, labels);
}

std::vector<Eigen::Matrix4d> read_poses(const std::filesystem::path& path) {
  std::vector<Eigen::Matrix4d> poses;
  for (const Line& line : text_lines(path)) {
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    pose.topRows<3>() = to_3x4(numbers_exactly(path, line, line.text, 12));
    poses.push_back(pose);
  }
  return poses;
}

void write_poses(const std::filesystem::path& path, const std::vector<Eigen::Matrix4d>& poses) {
  std::ostringstream out;
  out << std::setprecision(12);
  for (const auto& pose : poses) {
    append_3x4(out, pose.topRows<3>());
    out << '\n';
  }
  write_text_atomically(path, out.str());
}

Calibration read_calib(const std::filesystem::path& path) {
  Calibration calib;
  bool has_tr = false;
  for (const Line& line : text_lines(path)) {
    const auto colon = line.text.find(':');
    if (colon == std::string::npos) {
      fail(path, "line " + std::to_string(line.number) + ": expected 'KEY: 12 numbers'");
    }
    std::string key = line.text.substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    const auto m = to_3x4(numbers_exactly(path, line, line.text.substr(colon + 1), 12));
    if (key == "Tr" || key == "Tr_velo_to_cam") {
      calib.T_cam0_velo.topRows<3>() = m;
      has_tr = true;
    } else {
      calib.projections[key] = m;
    }
  }
  if (!has_tr) fail(path, "no 'Tr:' line (the velodyne-to-camera transform)");
  return calib;
}

void write_calib(const std::filesystem::path& path, const Calibration& calib) {
  std::ostringstream out;
  out << std::setprecision(12);
  for (const auto& [key, m] : calib.projections) {
    out << key << ": ";
    append_3x4(out, m);
    out << '\n';
  }
  out << "Tr: ";
  append_3x4(out, calib.T_cam0_velo.topRows<3>());
  out << '\n';
  write_text_atomically(path, out.str());
}

std::vector<double> read_times(const std::filesystem::path& path) {
  std::vector<double> times;
  for (const Line& line : text_lines(path)) times.push_back(numbers_exactly(path, line, line.text, 1)[0]);
  return times;
}

void write_times(const std::filesystem::path& path, const std::vector<double>& times) {
  std::ostringstream out;
  out << std::setprecision(12) << std::scientific;
  for (double t : times) out << t << '\n';
  write_text_atomically(path, out.str());
}

}  // namespace glidr::data
