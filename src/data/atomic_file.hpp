#pragma once
// Crash-safe output: bytes go to a temporary file beside the target, which replaces the target
// only on commit() (rename is atomic on POSIX). A writer destroyed before commit() removes its
// temporary file, so a failed or interrupted write never leaves a half-written output.
#include <cstddef>
#include <cstdio>
#include <filesystem>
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

/// Writes `text` to `target` through an AtomicFile.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

/// Reads a whole file; throws Error naming the file when it is missing or unreadable.
std::string read_file(const std::filesystem::path& path);

}  // namespace glidr
