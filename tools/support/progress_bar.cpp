#include "support/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace gendp::tools {

ProgressBar::ProgressBar(std::string label, std::int64_t total, std::int64_t start)
    : label_(std::move(label)),
      total_(std::max<std::int64_t>(total, 1)),
      start_(start),
      tty_(isatty(fileno(stderr)) != 0),
      t0_(std::chrono::steady_clock::now()),
      last_draw_(t0_ - std::chrono::hours(1)) {}

std::string ProgressBar::format_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  const long total = static_cast<long>(s + 0.5);
  char buf[32];
  if (total >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", total / 3600, (total % 3600) / 60);
  } else if (total >= 60) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", total / 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lds", total);
  }
  return buf;
}

void ProgressBar::update(std::int64_t done, const std::string& extra) {
  ++updates_;
  const auto now = std::chrono::steady_clock::now();
  // A terminal redraws in place 5 times a second; a log file gets a line every 15 s.
  if (now - last_draw_ < (tty_ ? std::chrono::milliseconds(200) : std::chrono::seconds(15))) return;
  last_draw_ = now;
  draw(done, extra, false);
}

void ProgressBar::finish(const std::string& extra) {
  draw(total_, extra, true);
}

void ProgressBar::stop_at(std::int64_t done, const std::string& extra) {
  draw(done, extra, true);
}

void ProgressBar::draw(std::int64_t done, const std::string& extra, bool final_line) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const double frac = std::clamp(double(done) / double(total_), 0.0, 1.0);
  const std::int64_t since = done - start_;
  const double rate = elapsed > 0 ? double(since) / elapsed : 0;
  const double eta = rate > 0 ? double(total_ - done) / rate : -1;
  char bar[21];
  const int filled = static_cast<int>(frac * 20);
  for (int i = 0; i < 20; ++i) bar[i] = i < filled ? '#' : '.';
  bar[20] = 0;
  std::fprintf(stderr, "%s%s [%s] %lld/%lld %5.1f%%  %s  %s %s", tty_ ? "\r" : "", label_.c_str(),
               bar, static_cast<long long>(done), static_cast<long long>(total_), 100 * frac,
               extra.c_str(), final_line ? "took" : "ETA",
               format_duration(final_line ? elapsed : eta).c_str());
  if (!tty_ || final_line) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace gendp::tools
