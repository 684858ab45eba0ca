#pragma once
// Helpers shared by the test suites: a scratch folder per test, and the real sample data.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace glidr::test {

/// A fresh, empty folder for the running test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() / ("glidr-test-" + std::string(info->test_suite_name()) + "-" +
                                                      info->name() + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::filesystem::path kitti_sample() {
  return std::filesystem::path(GLIDR_SHARED_DIR) / "data" / "kitti-00-sample" / "sequences" / "00";
}

/// 50 consecutive real KITTI 00 frames with KITTI's poses and calibration (no labels).
inline std::filesystem::path kitti_frames() {
  return std::filesystem::path(GLIDR_SHARED_DIR) / "data" / "kitti-00-frames-0-49" / "sequences" / "00";
}

inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

/// Fraction of `b`'s points within `radius` of some point of `a` (grid hashing, exact distances).
inline double fraction_within(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                              double radius) {
  auto cell = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    return (std::int64_t(std::floor(p.x() / radius) + dx) * 73856093) ^
           (std::int64_t(std::floor(p.y() / radius) + dy) * 19349663) ^
           (std::int64_t(std::floor(p.z() / radius) + dz) * 83492791);
  };
  std::unordered_map<std::int64_t, std::vector<Eigen::Vector3d>> grid;
  for (const auto& p : a) grid[cell(p, 0, 0, 0)].push_back(p);
  std::size_t near = 0;
  for (const auto& p : b) {
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          const auto it = grid.find(cell(p, dx, dy, dz));
          if (it == grid.end()) continue;
          for (const auto& q : it->second)
            if ((p - q).norm() < radius) found = true;
        }
    near += found;
  }
  return b.empty() ? 1.0 : double(near) / double(b.size());
}

/// What a run of the glidr binary (GLIDR_BINARY) printed and returned.
struct GlidrRun {
  int exit_code;
  std::string out, err;
};

/// Runs `glidr ARGS` as a user would, stderr captured through a file in `dir`; `shell_prefix`
/// (sh commands, e.g. a ulimit) runs first in the same shell.
inline GlidrRun run_glidr(const std::string& args, const TempDir& dir, const std::string& shell_prefix = "") {
  const auto err_path = dir / ".stderr";
  const std::string command = shell_prefix + std::string(GLIDR_BINARY) + " " + args + " 2>" + err_path.string();
  std::FILE* pipe = ::popen(command.c_str(), "r");
  std::string out;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  const int status = ::pclose(pipe);
  std::ifstream in(err_path);
  std::string err{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  in.close();
  std::filesystem::remove(err_path);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, err};
}

/// Expects `statement` to throw an exception whose message contains every one of `parts`.
#define EXPECT_ERROR_MENTIONS(statement, ...)                          \
  do {                                                                 \
    try {                                                              \
      statement;                                                       \
      ADD_FAILURE() << "expected an exception from " #statement;       \
    } catch (const std::exception& e) {                                \
      for (const std::string part : {__VA_ARGS__})                     \
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) \
            << "message '" << e.what() << "' lacks '" << part << "'";  \
    }                                                                  \
  } while (0)

}  // namespace glidr::test
