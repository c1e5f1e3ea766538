#pragma once
// A fixed set of worker threads started at construction, implementing core's Executor.
// parallel_for() wakes the workers, runs chunk 0 on the caller, and waits: no allocation
// and no thread creation after construction.
//
// Waiting spins first, then blocks. A policy step issues hundreds of short parallel_for
// calls; waking a blocked worker through the kernel for each one costs tens of microseconds
// and, worse, a worker the scheduler parked late shows up as the step's tail latency. So
// workers spin (with the CPU's pause hint) for `spin_us` after finishing a job, catching the
// next one without a syscall, and only then sleep on a condition variable; the caller spins
// the same way for the workers' chunks. Between control steps (100 ms apart) the workers
// sleep. spin_us = 0 gives the plain blocking pool (for machines shared with other loads).
// The default 2 ms outlasts the serial stretches between a step's parallel regions: measured
// on the 2-core dev VM (cpu preset, DDIM-16, 2 threads, 1000 steps), p99 / p50 was 1.47 with
// 200 us (workers fell asleep mid-step) and 1.10 with 2 ms.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "core/executor.h"

namespace gendp {

class ThreadPool final : public Executor {
 public:
  // threads >= 1 (the caller counts as one), spin_us >= 0; InitError otherwise.
  explicit ThreadPool(int threads, int spin_us = 2000);
  ~ThreadPool() override;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const override { return threads_; }
  void parallel_for(std::int64_t n, std::int64_t min_chunk, RangeFn fn) override;

 private:
  void worker(int index);

  int threads_;
  int spin_us_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  // The job of the current generation (written before generation_ is bumped).
  RangeFn* job_ = nullptr;
  std::int64_t n_ = 0;
  int chunks_ = 0;
};

}  // namespace gendp
