#include "platform/clock.h"

#include <cerrno>
#include <ctime>
#include <string>

#include "core/init_error.h"

namespace gendp::platform {
namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

std::int64_t checked_period(std::int64_t period_ns) {
  if (period_ns < 1 || period_ns > RateLoop::kMaxPeriodNs) {
    throw InitError("RateLoop: period_ns = " + std::to_string(period_ns) + " is outside [1, " +
                    std::to_string(RateLoop::kMaxPeriodNs) + "]");
  }
  return period_ns;
}

}  // namespace

std::int64_t SteadyClock::now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void SteadyClock::sleep_until(std::int64_t deadline_ns) {
  if (deadline_ns <= 0) return;  // CLOCK_MONOTONIC is positive after boot: already passed
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void FakeClock::sleep_until(std::int64_t deadline_ns) {
  if (deadline_ns <= now_) return;
  now_ = deadline_ns + wake_latency_;
  ++sleeps_;
}

RateLoop::RateLoop(Clock& clock, std::int64_t period_ns)
    : clock_(clock), period_ns_(checked_period(period_ns)), origin_ns_(clock.now_ns()) {}

RateLoop::RateLoop(Clock& clock, std::int64_t period_ns, std::int64_t first_deadline_ns)
    : clock_(clock), period_ns_(checked_period(period_ns)), origin_ns_(first_deadline_ns) {}

TickInfo RateLoop::begin_tick() {
  TickInfo info;
  info.index = static_cast<std::uint64_t>(next_index_);
  info.deadline_ns = next_deadline_ns();
  clock_.sleep_until(info.deadline_ns);
  info.start_ns = clock_.now_ns();
  return info;
}

void RateLoop::end_tick(const TickInfo& info) {
  const std::int64_t end = clock_.now_ns();
  const std::int64_t latency = info.start_ns - info.deadline_ns;
  const std::int64_t busy = end - info.start_ns;
  ++stats_.ticks;
  stats_.last_latency_ns = latency;
  if (latency > stats_.worst_latency_ns) stats_.worst_latency_ns = latency;
  if (busy > stats_.worst_busy_ns) stats_.worst_busy_ns = busy;

  ++next_index_;
  const std::int64_t next = next_deadline_ns();
  if (end > next) {
    ++stats_.overruns;
    // First grid point >= end: ceil((end - next) / period) more periods.
    const std::int64_t skip = (end - next + period_ns_ - 1) / period_ns_;
    next_index_ += skip;
    stats_.skipped_deadlines += static_cast<std::uint64_t>(skip);
  }
}

}  // namespace gendp::platform
