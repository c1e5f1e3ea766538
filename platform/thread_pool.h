#pragma once
// A fixed set of worker threads started at construction, implementing core's Executor.
// parallel_for() wakes the workers, runs chunk 0 on the caller, and waits: no allocation
// and no thread creation after construction.
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "core/executor.h"

namespace gendp {

class ThreadPool final : public Executor {
 public:
  // threads >= 1 (the caller counts as one); InitError otherwise.
  explicit ThreadPool(int threads);
  ~ThreadPool() override;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const override { return threads_; }
  void parallel_for(std::int64_t n, std::int64_t min_chunk, RangeFn fn) override;

 private:
  void worker(int index);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  // The job of the current generation.
  RangeFn* job_ = nullptr;
  std::int64_t n_ = 0;
  int chunks_ = 0;
  int pending_ = 0;
};

}  // namespace gendp
