#include "core/arena_plan.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "core/init_error.h"

namespace gendp {
namespace {

std::size_t align_up(std::size_t v, std::size_t a) {
  return (v + a - 1) / a * a;
}

bool is_pow2(std::size_t a) {
  return a != 0 && (a & (a - 1)) == 0;
}

bool lifetimes_overlap(const BufferRequest& a, const BufferRequest& b) {
  return a.first_op <= b.last_op && b.first_op <= a.last_op;
}

}  // namespace

BufferHandle ArenaPlan::add(BufferRequest r) {
  if (frozen_) throw InitError("arena plan: request '" + r.name + "' after the plan was frozen");
  if (!is_pow2(r.align)) {
    throw InitError("arena plan: request '" + r.name + "' has alignment " +
                    std::to_string(r.align) + ", not a power of two");
  }
  if (r.region == ArenaRegion::kScratch && (r.first_op < 0 || r.last_op < r.first_op)) {
    throw InitError("arena plan: scratch request '" + r.name + "' has lifetime [" +
                    std::to_string(r.first_op) + ", " + std::to_string(r.last_op) + "]");
  }
  requests_.push_back(std::move(r));
  return BufferHandle{static_cast<std::uint32_t>(requests_.size() - 1)};
}

BufferHandle ArenaPlan::persistent(std::string name, std::size_t bytes, std::size_t align) {
  BufferRequest r;
  r.name = std::move(name);
  r.bytes = bytes;
  r.align = align;
  r.region = ArenaRegion::kPersistent;
  return add(std::move(r));
}

BufferHandle ArenaPlan::scratch(std::string name, std::size_t bytes, int first_op, int last_op,
                                std::size_t align) {
  BufferRequest r;
  r.name = std::move(name);
  r.bytes = bytes;
  r.align = align;
  r.region = ArenaRegion::kScratch;
  r.first_op = first_op;
  r.last_op = last_op;
  return add(std::move(r));
}

void ArenaPlan::freeze() {
  if (frozen_) return;
  // Persistent: packed in request order.
  std::size_t top = 0;
  for (auto& r : requests_) {
    if (r.region != ArenaRegion::kPersistent) continue;
    r.offset = align_up(top, r.align);
    top = r.offset + r.bytes;
  }
  persistent_bytes_ = top;

  // Scratch: greedy by size (largest first, ties by request order), each placed at the
  // lowest aligned offset that collides with no already placed buffer alive at the same
  // time. Offsets are relative to scratch_base(), which is kArenaAlignment aligned.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < requests_.size(); ++i) {
    if (requests_[i].region == ArenaRegion::kScratch) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return requests_[a].bytes > requests_[b].bytes;
  });
  std::vector<std::size_t> placed;
  scratch_high_water_ = 0;
  for (std::size_t i : order) {
    BufferRequest& r = requests_[i];
    // Live neighbours sorted by offset; walk the gaps between them.
    std::vector<std::size_t> live;
    for (std::size_t j : placed) {
      if (lifetimes_overlap(r, requests_[j]) && requests_[j].bytes > 0) live.push_back(j);
    }
    std::sort(live.begin(), live.end(), [&](std::size_t a, std::size_t b) {
      return requests_[a].offset < requests_[b].offset;
    });
    std::size_t candidate = 0;
    for (std::size_t j : live) {
      const BufferRequest& o = requests_[j];
      if (candidate + r.bytes <= o.offset) break;  // fits in the gap below o
      candidate = std::max(candidate, align_up(o.offset + o.bytes, r.align));
    }
    r.offset = candidate;
    scratch_high_water_ = std::max(scratch_high_water_, r.offset + r.bytes);
    placed.push_back(i);
  }
  // Alignment padding can, rarely, make the greedy overlay larger than laying every
  // buffer out in sequence; never return a plan worse than no sharing at all.
  if (scratch_high_water_ > scratch_unshared_bytes()) {
    std::size_t top_s = 0;
    for (auto& r : requests_) {
      if (r.region != ArenaRegion::kScratch) continue;
      r.offset = align_up(top_s, r.align);
      top_s = r.offset + r.bytes;
    }
    scratch_high_water_ = top_s;
  }
  frozen_ = true;
}

const BufferRequest& ArenaPlan::request(BufferHandle h) const {
  if (!h.valid() || h.id >= requests_.size()) {
    throw InitError("arena plan: invalid buffer handle " + std::to_string(h.id));
  }
  return requests_[h.id];
}

std::size_t ArenaPlan::scratch_base() const {
  return align_up(persistent_bytes_, kArenaAlignment);
}

std::size_t ArenaPlan::scratch_unshared_bytes() const {
  std::size_t total = 0;
  for (const auto& r : requests_) {
    if (r.region == ArenaRegion::kScratch) total = align_up(total, r.align) + r.bytes;
  }
  return total;
}

std::string ArenaPlan::report() const {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-32s %-10s %12s %12s %s\n", "buffer", "region", "bytes",
                "offset", "ops");
  out += line;
  for (const auto& r : requests_) {
    const bool scratch = r.region == ArenaRegion::kScratch;
    const std::size_t abs = scratch ? scratch_base() + r.offset : r.offset;
    if (scratch) {
      std::snprintf(line, sizeof line, "%-32s %-10s %12zu %12zu [%d, %d]\n", r.name.c_str(),
                    "scratch", r.bytes, abs, r.first_op, r.last_op);
    } else {
      std::snprintf(line, sizeof line, "%-32s %-10s %12zu %12zu\n", r.name.c_str(), "persistent",
                    r.bytes, abs);
    }
    out += line;
  }
  std::snprintf(line, sizeof line,
                "persistent %zu B, scratch high-water %zu B (unshared %zu B), total %zu B\n",
                persistent_bytes_, scratch_high_water_, scratch_unshared_bytes(), total_bytes());
  out += line;
  return out;
}

}  // namespace gendp
