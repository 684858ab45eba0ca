#pragma once
// Progress of long work on stderr: "label  done/total  rate  ETA  extra". On a terminal the line
// is redrawn in place; otherwise a line is printed every few seconds, so logs stay short.
#include <chrono>
#include <string>

namespace glidr {

class Progress {
 public:
  Progress(std::string label, std::size_t total, std::string unit = "frames");
  /// Reports `done` items; `extra` is appended (e.g. "loss 0.12").
  void update(std::size_t done, const std::string& extra = "");
  /// Prints the final line with the items last reported done: work stopped early (a frame
  /// limit) says how far it got, not the total.
  void finish(const std::string& extra = "");
  double elapsed_seconds() const;
  /// $GLIDR_PROGRESS_SECONDS (the pace of a log's lines), or `fallback` where it is unset or empty; throws
  /// Error where it is anything but a number of seconds >= 0 (glidr checks it at start-up, before
  /// any output is written).
  static double environment_interval(double fallback);

 private:
  void print(std::size_t done, const std::string& extra, bool final_line);
  std::string label_, unit_;
  std::size_t total_, done_ = 0;
  bool tty_;
  double interval_s_;  // between lines: $GLIDR_PROGRESS_SECONDS, else 0.2 s on a terminal and 5 s in a log
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace glidr
