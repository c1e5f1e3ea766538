#include "core/arena.h"

#include <cstdint>
#include <new>

namespace gendp {
namespace {

std::byte* allocate_aligned(std::size_t bytes) {
  // At least one alignment unit so an empty plan still has a valid base pointer.
  const std::size_t n = bytes == 0 ? kArenaAlignment : bytes;
  return static_cast<std::byte*>(::operator new (n, std::align_val_t{kArenaAlignment}));
}

std::string mib(std::size_t bytes) {
  return std::to_string(bytes) + " B";
}

}  // namespace

void Arena::FreeAligned::operator()(std::byte* p) const {
  ::operator delete (p, std::align_val_t{kArenaAlignment});
}

Arena::Arena(ArenaPlan& plan) {
  plan.freeze();
  capacity_ = plan.total_bytes();
  owned_.reset(allocate_aligned(capacity_));
  base_ = owned_.get();
  bind(plan);
}

Arena::Arena(ArenaPlan& plan, std::size_t capacity) {
  capacity_ = capacity;
  plan.freeze();
  bind(plan);  // checks the fit before allocating anything
  owned_.reset(allocate_aligned(capacity_));
  base_ = owned_.get();
}

Arena::Arena(ArenaPlan& plan, std::span<std::byte> external) {
  if (reinterpret_cast<std::uintptr_t>(external.data()) % kArenaAlignment != 0) {
    throw InitError("arena: external buffer is not " + std::to_string(kArenaAlignment) +
                    "-byte aligned");
  }
  capacity_ = external.size();
  base_ = external.data();
  plan.freeze();
  bind(plan);
}

std::size_t Arena::absolute_offset(const BufferRequest& r) const {
  return r.region == ArenaRegion::kScratch ? plan_.scratch_base() + r.offset : r.offset;
}

void Arena::bind(ArenaPlan& plan) {
  plan_ = plan;
  // Walk the requests in the order they are laid out so the first one that crosses the
  // end is the one named.
  for (const auto& r : plan.requests()) {
    if (r.region != ArenaRegion::kPersistent) continue;
    if (r.offset + r.bytes > capacity_) {
      const std::size_t remaining = r.offset < capacity_ ? capacity_ - r.offset : 0;
      throw InitError("arena too small: persistent buffer '" + r.name + "' needs " + mib(r.bytes) +
                      ", " + mib(remaining) + " remain of " + mib(capacity_) + " (the plan needs " +
                      mib(plan.total_bytes()) + ")");
    }
  }
  const BufferRequest* worst = nullptr;
  for (const auto& r : plan.requests()) {
    if (r.region != ArenaRegion::kScratch) continue;
    if (plan.scratch_base() + r.offset + r.bytes > capacity_ &&
        (!worst || r.offset + r.bytes > worst->offset + worst->bytes)) {
      worst = &r;
    }
  }
  if (worst) {
    const std::size_t start = plan.scratch_base() + worst->offset;
    const std::size_t remaining = start < capacity_ ? capacity_ - start : 0;
    throw InitError("arena too small: scratch buffer '" + worst->name + "' needs " +
                    mib(worst->bytes) + ", " + mib(remaining) + " remain of " + mib(capacity_) +
                    " (the plan needs " + mib(plan.total_bytes()) + ")");
  }
}

}  // namespace gendp
