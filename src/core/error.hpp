#pragma once
// One exception type for every failure the user can cause (bad file, bad parameter): its message
// is one line that names the file or parameter and the problem. The CLI prints it and exits 1.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace glidr {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws Error("<path>: <problem>").
[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem);

}  // namespace glidr
