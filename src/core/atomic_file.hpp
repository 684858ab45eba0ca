#pragma once
// Crash-safe output: bytes go to a temporary file beside the target, which replaces the target
// only on commit() (rename is atomic on POSIX). A writer destroyed before commit() removes its
// temporary file, so a failed or interrupted write never leaves a half-written output.
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

namespace glidr {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* bytes, std::size_t size);
  void write(const std::string& text) { write(text.data(), text.size()); }
  /// Flushes, closes and renames onto the target; throws Error (disk full, ...) naming the target.
  void commit();

  const std::filesystem::path& target() const { return target_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
};

/// The same promise for a writer that opens its file itself (a ROS bag): it writes to
/// temporary(), a path beside the target named as AtomicFile names its temporaries, which
/// commit() renames onto the target and the destructor otherwise removes.
class AtomicPath {
 public:
  explicit AtomicPath(std::filesystem::path target);
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;
  const std::filesystem::path& temporary() const { return temporary_; }
  /// Renames the temporary onto the target; throws Error naming the target when it cannot.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_ = false;
};

/// An output folder made for one run: created (with its missing parents) on construction, and
/// unless keep() is called, removed again on destruction as far as it holds no file, so that a
/// run that fails leaves the file system as it found it (whole files already written stay).
class OutputFolder {
 public:
  explicit OutputFolder(const std::filesystem::path& folder);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  void keep() { created_.reset(); }

 private:
  std::optional<std::filesystem::path> created_;  // the outermost folder this made, if any
};

/// Removes the temporaries that AtomicFiles of processes no longer running left in `folder`
/// (a run killed while writing); returns how many. Another live process's are kept.
int remove_stale_temporaries(const std::filesystem::path& folder);

/// Fails naming `target` unless its folder exists and is writable: checked before a long run, so
/// that it does not end in an error it could have given at the start.
void check_output_target(const std::filesystem::path& target);

/// Writes `text` to `target` through an AtomicFile.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

/// Reads a whole file; throws Error naming the file when it is missing or unreadable.
std::string read_file(const std::filesystem::path& path);

}  // namespace glidr
