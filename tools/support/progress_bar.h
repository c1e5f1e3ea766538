#pragma once
// A one-line terminal progress bar for long commands (train, collect, eval):
//   [#######.............]  350/1000  35.0%  loss 0.0412  lr 9.8e-05  41.2 samples/s  ETA 2m31s
// Redrawn in place with '\r' at most every `min_interval_s` on a terminal; when stderr is
// not a terminal (CI logs) it prints a plain line every `log_every` updates instead.
#include <chrono>
#include <cstdint>
#include <string>

namespace gendp::tools {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::int64_t total, std::int64_t start = 0);
  // done = items finished so far; extra = the caller's fields ("loss 0.04  lr 1e-4").
  void update(std::int64_t done, const std::string& extra = "");
  void finish(const std::string& extra = "");
  // The final line of a run that stopped early, at `done` of total.
  void stop_at(std::int64_t done, const std::string& extra = "");

  static std::string format_duration(double seconds);  // "2m31s", "1h04m", "12s"

 private:
  void draw(std::int64_t done, const std::string& extra, bool final_line);

  std::string label_;
  std::int64_t total_, start_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_, last_draw_;
  std::int64_t updates_ = 0;
};

}  // namespace gendp::tools
