#pragma once
// Where the read-only reference data lives: $GLIDR_SHARED, else ../shared beside the source tree.
#include <cstdlib>
#include <filesystem>

namespace glidr::cli {

inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("GLIDR_SHARED")) return env;
  return GLIDR_DEFAULT_SHARED_DIR;
}

inline std::filesystem::path kitti_sample_sequence() {
  return shared_dir() / "data" / "kitti-00-sample" / "sequences" / "00";
}

}  // namespace glidr::cli
