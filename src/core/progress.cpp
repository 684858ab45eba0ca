#include "core/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/error.hpp"

namespace glidr {

Progress::Progress(std::string label, std::size_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      tty_(::isatty(2) != 0),
      interval_s_(environment_interval(tty_ ? 0.2 : 5.0)),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

double Progress::environment_interval(double fallback) {
  const char* env = std::getenv("GLIDR_PROGRESS_SECONDS");  // a log's own pace, e.g. 0 for every step
  if (!env || !*env) return fallback;
  char* end = nullptr;
  const double seconds = std::strtod(env, &end);
  if (end == env || *end != '\0' || !std::isfinite(seconds) || seconds < 0) {
    throw Error(std::string("GLIDR_PROGRESS_SECONDS='") + env + "' is not a number of seconds >= 0");
  }
  return seconds;
}

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(std::size_t done, const std::string& extra) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < interval_s_) return;
  last_print_ = now;
  print(done, extra, false);
}

void Progress::finish(const std::string& extra) { print(done_, extra, true); }

void Progress::print(std::size_t done, const std::string& extra, bool final_line) {
  const double elapsed = elapsed_seconds();
  const double rate = elapsed > 0 ? double(done) / elapsed : 0.0;
  const double eta = rate > 0 && total_ > done ? double(total_ - done) / rate : 0.0;
  char line[512];
  std::snprintf(line, sizeof line, "%s  %zu/%zu %s  %.3g %s/s  %s %.0f s%s%s", label_.c_str(), done, total_,
                unit_.c_str(), rate, unit_.c_str(), final_line ? "took" : "ETA", final_line ? elapsed : eta,
                extra.empty() ? "" : "  ", extra.c_str());
  std::fprintf(stderr, tty_ ? "\r\033[K%s%s" : "%s%s", line, final_line || !tty_ ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace glidr
