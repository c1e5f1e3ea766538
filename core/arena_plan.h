#pragma once
// ArenaPlan: the list of buffers a configured pipeline needs, and where each one lives.
//
// Two regions, as in TFLite Micro: persistent buffers (weights, tables, plans) are packed
// one after another at the bottom; per-step scratch buffers live above them and are
// overlaid by a greedy lifetime-aware planner -- two scratch buffers share bytes only if
// their [first_op, last_op] intervals are disjoint. The plan is built once at init and
// frozen; Arena then hands out typed views at the planned offsets.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gendp {

inline constexpr std::size_t kArenaAlignment = 64;

enum class ArenaRegion : std::uint8_t { kPersistent, kScratch };

struct BufferHandle {
  std::uint32_t id = UINT32_MAX;
  bool valid() const { return id != UINT32_MAX; }
};

struct BufferRequest {
  std::string name;
  std::size_t bytes = 0;
  std::size_t align = kArenaAlignment;
  ArenaRegion region = ArenaRegion::kPersistent;
  int first_op = 0;  // scratch only: first and last op (inclusive) that touch the buffer
  int last_op = 0;
  std::size_t offset = 0;  // assigned by freeze(): persistent from 0, scratch from scratch base
};

class ArenaPlan {
 public:
  BufferHandle persistent(std::string name, std::size_t bytes, std::size_t align = kArenaAlignment);
  BufferHandle scratch(std::string name, std::size_t bytes, int first_op, int last_op,
                       std::size_t align = kArenaAlignment);

  template <class T>
  BufferHandle persistent_array(std::string name, std::size_t count) {
    return persistent(std::move(name), count * sizeof(T), align_for<T>());
  }
  template <class T>
  BufferHandle scratch_array(std::string name, std::size_t count, int first_op, int last_op) {
    return scratch(std::move(name), count * sizeof(T), first_op, last_op, align_for<T>());
  }

  // Assigns every offset. Idempotent; no request may be added afterwards.
  void freeze();
  bool frozen() const { return frozen_; }

  const BufferRequest& request(BufferHandle h) const;
  const std::vector<BufferRequest>& requests() const { return requests_; }

  // High-water marks, in bytes, valid after freeze(). The scratch region starts at
  // scratch_base() = persistent_bytes() rounded up to kArenaAlignment.
  std::size_t persistent_bytes() const { return persistent_bytes_; }
  std::size_t scratch_base() const;
  std::size_t scratch_high_water() const { return scratch_high_water_; }
  // What scratch would need if nothing were shared (to show what the overlay saves).
  std::size_t scratch_unshared_bytes() const;
  std::size_t total_bytes() const { return scratch_base() + scratch_high_water_; }

  // A table of every buffer (name, region, bytes, offset, lifetime) and the totals.
  std::string report() const;

 private:
  template <class T>
  static constexpr std::size_t align_for() {
    return alignof(T) > kArenaAlignment ? alignof(T) : kArenaAlignment;
  }
  BufferHandle add(BufferRequest r);

  std::vector<BufferRequest> requests_;
  std::size_t persistent_bytes_ = 0;
  std::size_t scratch_high_water_ = 0;
  bool frozen_ = false;
};

}  // namespace gendp
