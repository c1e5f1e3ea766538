#pragma once
// Clocks and the fixed-rate loop.
//
//  - Clock: now_ns() (monotonic nanoseconds, arbitrary epoch) and sleep_until(deadline_ns).
//  - SteadyClock: CLOCK_MONOTONIC; sleep_until is an absolute clock_nanosleep (EINTR is
//    retried), so sleeping never accumulates relative-sleep error.
//  - FakeClock: manual time for tests. sleep_until(d) jumps to d (+ an optional simulated
//    wake-up latency) when d is in the future and returns at once otherwise; advance(dt)
//    moves time forward. Not thread-safe.
//  - RateLoop: runs a callback at a fixed period on absolute deadlines
//    d_k = start + k * period, so timing error never accumulates (no drift).
//
// RateLoop semantics, per tick (deadline d):
//   sleep_until(d); start = now(); latency = start - d; callback(info); end = now().
//   The tick overruns when end > d + period (it finished after the next deadline). Then the
//   loop skips the deadlines already passed: the next deadline is the first grid point
//   d + m * period >= end (m >= 2), and the m - 1 skipped grid points are counted in
//   skipped_deadlines. The grid itself never shifts. end == d + period is on time.
//   Latency is measured from the deadline to the callback's start (wake-up and scheduling
//   lateness); busy is the callback's duration. Stats keep the worst of each.
//
// Errors: RateLoop's constructor throws gendp::InitError naming "period_ns" unless
// 1 <= period_ns <= kMaxPeriodNs (1 hour; keeps deadline arithmetic far from int64 overflow
// for 290 years of uptime). Nothing else throws; tick() allocates nothing.
#include <cstdint>
#include <utility>

namespace gendp::platform {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() = 0;
  // Returns at or after deadline_ns (at once if it has passed).
  virtual void sleep_until(std::int64_t deadline_ns) = 0;
};

class SteadyClock final : public Clock {
 public:
  std::int64_t now_ns() override;
  void sleep_until(std::int64_t deadline_ns) override;
};

class FakeClock final : public Clock {
 public:
  explicit FakeClock(std::int64_t start_ns = 0) : now_(start_ns) {}
  std::int64_t now_ns() override { return now_; }
  // Jumps to deadline + wake_latency if the deadline is in the future; else returns.
  void sleep_until(std::int64_t deadline_ns) override;
  // Moves time forward by dt_ns; dt_ns <= 0 does nothing (the clock is monotonic).
  void advance(std::int64_t dt_ns) {
    if (dt_ns > 0) now_ += dt_ns;
  }
  // Simulated lateness of every future sleep (>= 0; negative is taken as 0).
  void set_wake_latency(std::int64_t ns) { wake_latency_ = ns > 0 ? ns : 0; }
  // How many sleep_until calls actually waited (deadline in the future).
  std::uint64_t sleeps() const { return sleeps_; }

 private:
  std::int64_t now_;
  std::int64_t wake_latency_ = 0;
  std::uint64_t sleeps_ = 0;
};

struct RateLoopStats {
  std::uint64_t ticks = 0;              // callbacks run
  std::uint64_t overruns = 0;           // ticks that ended after the next deadline
  std::uint64_t skipped_deadlines = 0;  // grid points dropped after overruns
  std::int64_t worst_latency_ns = 0;    // max(start - deadline)
  std::int64_t last_latency_ns = 0;
  std::int64_t worst_busy_ns = 0;  // max(end - start)
};

// What the callback is told about its tick.
struct TickInfo {
  std::uint64_t index = 0;  // grid index k of the deadline (skipped ones are not run)
  std::int64_t deadline_ns = 0;
  std::int64_t start_ns = 0;
};

class RateLoop {
 public:
  static constexpr std::int64_t kMaxPeriodNs = 3'600'000'000'000;

  // The first deadline is clock.now_ns() at construction.
  RateLoop(Clock& clock, std::int64_t period_ns);
  // The first deadline is first_deadline_ns.
  RateLoop(Clock& clock, std::int64_t period_ns, std::int64_t first_deadline_ns);

  // Waits for the next deadline and runs callback(const TickInfo&) once.
  template <class F>
  void tick(F&& callback) {
    const TickInfo info = begin_tick();
    std::forward<F>(callback)(info);
    end_tick(info);
  }
  // n ticks in a row.
  template <class F>
  void run(std::uint64_t n, F&& callback) {
    for (std::uint64_t i = 0; i < n; ++i) tick(callback);
  }

  std::int64_t period_ns() const { return period_ns_; }
  std::int64_t next_deadline_ns() const { return origin_ns_ + next_index_ * period_ns_; }
  const RateLoopStats& stats() const { return stats_; }

 private:
  TickInfo begin_tick();
  void end_tick(const TickInfo& info);

  Clock& clock_;
  std::int64_t period_ns_;
  std::int64_t origin_ns_;       // deadline of grid index 0
  std::int64_t next_index_ = 0;  // grid index of the next deadline
  RateLoopStats stats_;
};

}  // namespace gendp::platform
