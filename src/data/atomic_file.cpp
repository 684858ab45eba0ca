#include "data/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "data/error.hpp"

namespace glidr {

namespace {
std::atomic<unsigned> g_counter{0};
}

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  const auto parent = target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(parent)) fail(target_, "output directory does not exist");
  temporary_ = parent / ("." + target_.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                         "-" + std::to_string(g_counter++));
  file_ = std::fopen(temporary_.c_str(), "wb");
  if (!file_) fail(target_, std::string("cannot write: ") + std::strerror(errno));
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
    fail(target_, std::string("write failed: ") + std::strerror(errno));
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
    fail(target_, std::string("write failed: ") + std::strerror(flushed ? errno : flush_errno));
  }
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const int rename_errno = errno;
    std::filesystem::remove(temporary_, ignored);
    fail(target_, std::string("cannot replace: ") + std::strerror(rename_errno));
  }
}

void write_text_atomically(const std::filesystem::path& target, const std::string& text) {
  AtomicFile file(target);
  file.write(text);
  file.commit();
}

std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) fail(path, "read failed");
  return contents.str();
}

}  // namespace glidr
