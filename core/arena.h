#pragma once
// Arena: the one 64-byte-aligned block every runtime buffer lives in.
//
// The size comes from the frozen ArenaPlan (or a fixed capacity from the config, e.g. a
// static buffer on the target); binding a plan that does not fit fails at init naming the
// request, the bytes remaining and the total. After binding, view<T>() returns spans into
// the block; nothing here touches the heap again.
#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "core/arena_plan.h"
#include "core/init_error.h"

namespace gendp {

class Arena {
 public:
  // Owns a block of exactly plan.total_bytes() (the plan is frozen if it is not already).
  explicit Arena(ArenaPlan& plan);
  // Owns a block of `capacity` bytes; throws InitError if the plan needs more.
  Arena(ArenaPlan& plan, std::size_t capacity);
  // Uses caller memory (e.g. a static buffer); must be kArenaAlignment aligned.
  Arena(ArenaPlan& plan, std::span<std::byte> external);

  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;
  Arena(Arena&&) noexcept = default;
  Arena& operator=(Arena&&) noexcept = default;

  std::size_t capacity() const { return capacity_; }
  std::size_t used_bytes() const { return plan_.total_bytes(); }
  const ArenaPlan& plan() const { return plan_; }

  std::byte* data(BufferHandle h) const { return base_ + absolute_offset(plan_.request(h)); }

  // Typed view of a planned buffer. Meant for init: it validates the handle and that the
  // buffer holds a whole number of T.
  template <class T>
  std::span<T> view(BufferHandle h) const {
    const BufferRequest& r = plan_.request(h);
    if (r.bytes % sizeof(T) != 0 || r.align < alignof(T)) {
      throw InitError("arena: buffer '" + r.name + "' (" + std::to_string(r.bytes) +
                      " B) is not an array of " + std::to_string(sizeof(T)) + "-byte elements");
    }
    return {reinterpret_cast<T*>(base_ + absolute_offset(r)), r.bytes / sizeof(T)};
  }

 private:
  struct FreeAligned {
    void operator()(std::byte* p) const;
  };
  void bind(ArenaPlan& plan);
  std::size_t absolute_offset(const BufferRequest& r) const;

  std::unique_ptr<std::byte[], FreeAligned> owned_;
  std::byte* base_ = nullptr;
  std::size_t capacity_ = 0;
  ArenaPlan plan_;  // a frozen copy: the arena does not depend on the caller's plan
};

}  // namespace gendp
