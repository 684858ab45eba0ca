// Progress lines on stderr: the final line says how far the work got.
#include <gtest/gtest.h>

#include <string>

#include "core/progress.hpp"

namespace glidr {
namespace {

std::string final_line(std::size_t total, std::size_t done) {
  testing::internal::CaptureStderr();
  {
    Progress progress("eval", total, "files");
    for (std::size_t i = 1; i <= done; ++i) progress.update(i);
    progress.finish("7 frames");
  }
  const std::string err = testing::internal::GetCapturedStderr();
  const auto start = err.rfind('\n', err.size() - 2);
  return err.substr(start == std::string::npos ? 0 : start + 1);
}

TEST(Progress, TheFinalLineSaysHowFarWorkThatStoppedEarlyGot) {
  const std::string line = final_line(5, 2);  // e.g. --max-frames reached within the second file
  EXPECT_EQ(line.rfind("eval  2/5 files", 0), 0u) << line;
  EXPECT_NE(line.find("took"), std::string::npos) << line;
  EXPECT_NE(line.find("7 frames\n"), std::string::npos) << line;
}

TEST(Progress, TheFinalLineOfFinishedWorkSaysAllOfIt) {
  const std::string line = final_line(5, 5);
  EXPECT_EQ(line.rfind("eval  5/5 files", 0), 0u) << line;
}

}  // namespace
}  // namespace glidr
