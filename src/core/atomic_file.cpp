#include "core/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace glidr {

namespace {
std::atomic<unsigned> g_counter{0};

/// ".NAME.tmp-PID-COUNTER" beside `target`, whose folder must exist.
std::filesystem::path temporary_beside(const std::filesystem::path& target) {
  const auto parent = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(parent)) fail_io(target, "output directory does not exist");
  return parent /
         ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_counter++));
}
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temporary_ = temporary_beside(target_);
  file_ = std::fopen(temporary_.c_str(), "wb");
  if (!file_) fail_io(target_, std::string("cannot write: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
  }
}

void AtomicFile::write(const void* bytes, std::size_t size) {
  if (!file_) fail(target_, "write after commit");
  if (size > 0 && std::fwrite(bytes, 1, size, file_) != size) {
    fail_io(target_, std::string("write failed: ") + std::strerror(errno));
  }
}

void AtomicFile::commit() {
  if (!file_) fail(target_, "committed twice");
  const bool flushed = std::fflush(file_) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  std::error_code ignored;
  if (!flushed || !closed) {
    std::filesystem::remove(temporary_, ignored);
    fail_io(target_, std::string("write failed: ") + std::strerror(flushed ? errno : flush_errno));
  }
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const int rename_errno = errno;
    std::filesystem::remove(temporary_, ignored);
    fail(target_, std::string("cannot replace: ") + std::strerror(rename_errno));
  }
}

AtomicPath::AtomicPath(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_beside(target_)) {}

AtomicPath::~AtomicPath() {
  if (committed_) return;
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void AtomicPath::commit() {
  if (committed_) fail(target_, "committed twice");
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const int rename_errno = errno;
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
    fail(target_, std::string("cannot replace: ") + std::strerror(rename_errno));
  }
  committed_ = true;
}

namespace {
/// Removes the folders under and including `folder` that hold no file; true if `folder` went.
bool remove_empty_folders(const std::filesystem::path& folder) {
  std::error_code ec;
  bool empty = true;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    empty &= entry.is_directory(ec) && !entry.is_symlink(ec) && remove_empty_folders(entry.path());
  return !ec && empty && std::filesystem::remove(folder, ec);
}
}  // namespace

OutputFolder::OutputFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  auto outermost = folder;
  while (!outermost.empty() && !std::filesystem::exists(outermost, ec) && outermost.has_parent_path() &&
         !std::filesystem::exists(outermost.parent_path(), ec))
    outermost = outermost.parent_path();
  const bool existed = std::filesystem::exists(folder, ec);
  std::filesystem::create_directories(folder, ec);
  if (ec || !std::filesystem::is_directory(folder))
    fail(folder, "cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
  if (existed && ::access(folder.c_str(), W_OK) != 0)
    fail(folder, std::string("cannot write to the output folder: ") + std::strerror(errno));
  if (!existed) created_ = outermost;
}

OutputFolder::~OutputFolder() {
  if (created_) remove_empty_folders(*created_);
}

int remove_stale_temporaries(const std::filesystem::path& folder) {
  std::error_code ec;
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    // ".NAME.tmp-PID-COUNTER", as AtomicFile names them.
    const std::string name = entry.path().filename().string();
    const std::size_t tag = name.rfind(".tmp-");
    if (name.empty() || name[0] != '.' || tag == std::string::npos || !entry.is_regular_file(ec)) continue;
    const std::string rest = name.substr(tag + 5);
    const std::size_t dash = rest.find('-');
    if (dash == 0 || dash > 9 || dash == std::string::npos ||
        rest.find_first_not_of("0123456789-") != std::string::npos)
      continue;
    const long pid = std::stol(rest.substr(0, dash));
    if (pid == ::getpid() || ::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
    removed += std::filesystem::remove(entry.path(), ec);
  }
  return removed;
}

void check_output_target(const std::filesystem::path& target) {
  const auto parent = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec)) fail_io(target, "output directory does not exist");
  if (::access(parent.c_str(), W_OK) != 0) fail_io(target, std::string("cannot write: ") + std::strerror(errno));
}

void write_text_atomically(const std::filesystem::path& target, const std::string& text) {
  AtomicFile file(target);
  file.write(text);
  file.commit();
}

std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail_io(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, expected a file");
  // Resource bound: the text and PLY files read whole are refused above 1 GiB, before reading.
  constexpr std::uintmax_t kMaxBytes = std::uintmax_t(1) << 30;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxBytes) fail(path, std::to_string(size) + " bytes is more than the 1 GiB this reader accepts");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_io(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) fail_io(path, "read failed");
  return contents.str();
}

}  // namespace glidr
