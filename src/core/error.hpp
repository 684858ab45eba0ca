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

/// The failures of the file system itself (a missing file or folder, one that cannot be opened,
/// read or written), as opposed to a file whose content is bad: the Python module raises OSError
/// for these and ValueError for the others; the command treats both alike.
class IoError : public Error {
 public:
  using Error::Error;
};

/// Throws Error("<path>: <problem>").
[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem);
/// Throws IoError("<path>: <problem>").
[[noreturn]] void fail_io(const std::filesystem::path& path, const std::string& problem);

/// work(), with a content Error it throws (a projection's refusal of a scan, found deep in a
/// library) thrown again as "<path>: <its message>"; an IoError names its file already.
template <class Work>
decltype(auto) naming(const std::filesystem::path& path, Work&& work) {
  try {
    return work();
  } catch (const IoError&) {
    throw;
  } catch (const Error& e) {
    fail(path, e.what());
  }
}

}  // namespace glidr
