#pragma once
// Helpers shared by the test suites: a scratch folder per test, and the real sample data.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace glidr::test {

/// A fresh, empty folder for the running test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("glidr-test-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" + std::to_string(::getpid()));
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

inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

/// Expects `statement` to throw an exception whose message contains every one of `parts`.
#define EXPECT_ERROR_MENTIONS(statement, ...)                                         \
  do {                                                                                \
    try {                                                                             \
      statement;                                                                      \
      ADD_FAILURE() << "expected an exception from " #statement;                      \
    } catch (const std::exception& e) {                                               \
      for (const std::string part : {__VA_ARGS__})                                    \
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos)                \
            << "message '" << e.what() << "' lacks '" << part << "'";                 \
    }                                                                                 \
  } while (0)

}  // namespace glidr::test
