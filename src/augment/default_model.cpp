#include "augment/default_model.hpp"

#include <cstdlib>

#include "core/error.hpp"

namespace glidr::augment {

std::filesystem::path default_model() {
  std::filesystem::path path = std::filesystem::path(GLIDR_MODELS_DIR) / "glidr-sparse-town" / "model.pt";
  if (const char* env = std::getenv("GLIDR_MODEL")) {
    if (*env == '\0')
      throw Error("GLIDR_MODEL is set but empty (unset it for the shipped model, or name a checkpoint)");
    path = env;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail_io(path, "no such checkpoint (the default model; give --model)");
  return path;
}

}  // namespace glidr::augment
