#pragma once
// How a runtime component spreads work over threads without owning them. core knows only
// this interface (no OS in core); platform/thread_pool.h implements it with std::thread,
// started once at init. parallel_for() splits [0, n) into contiguous chunks, calls fn on
// each and returns when all are done; it allocates nothing and throws nothing.
#include <cstdint>

namespace gendp {

// A non-owning reference to a callable `void(std::int64_t begin, std::int64_t end)`.
// Lives only for the duration of the parallel_for call that receives it.
class RangeFn {
 public:
  template <class F>
  RangeFn(F& f)  // NOLINT: implicit on purpose, like std::function_ref
      : obj_(&f),
        call_([](void* o, std::int64_t b, std::int64_t e) { (*static_cast<F*>(o))(b, e); }) {}
  void operator()(std::int64_t begin, std::int64_t end) const { call_(obj_, begin, end); }

 private:
  void* obj_;
  void (*call_)(void*, std::int64_t, std::int64_t);
};

class Executor {
 public:
  virtual ~Executor() = default;
  virtual int threads() const = 0;
  // Runs fn over [0, n) in at most threads() chunks of at least min_chunk items.
  // Chunk boundaries depend only on (n, threads, min_chunk), so results are deterministic
  // as long as fn writes disjoint outputs per index.
  virtual void parallel_for(std::int64_t n, std::int64_t min_chunk, RangeFn fn) = 0;
};

// Runs everything on the calling thread: the default, and what tests use.
class SerialExecutor final : public Executor {
 public:
  int threads() const override { return 1; }
  void parallel_for(std::int64_t n, std::int64_t, RangeFn fn) override {
    if (n > 0) fn(0, n);
  }
};

// The chunking rule every Executor uses: chunk i of k over [0, n).
inline void chunk_range(std::int64_t n, int k, int i, std::int64_t* begin, std::int64_t* end) {
  const std::int64_t base = n / k, extra = n % k;
  *begin = i * base + (i < extra ? i : extra);
  *end = *begin + base + (i < extra ? 1 : 0);
}

inline int chunk_count(std::int64_t n, int threads, std::int64_t min_chunk) {
  if (n <= 0) return 0;
  if (min_chunk < 1) min_chunk = 1;
  std::int64_t k = n / min_chunk;
  if (k < 1) k = 1;
  return static_cast<int>(k < threads ? k : threads);
}

}  // namespace gendp
