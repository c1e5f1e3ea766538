#include "platform/dds/view_sync.h"

#include <cmath>

namespace gendp::dds {

SyncDecision check_views(std::span<const double> stamps, double now, const ViewSyncConfig& cfg) {
  SyncDecision d;
  if (stamps.empty()) {
    d.result = SyncResult::kMissing;
    return d;
  }
  double newest = -INFINITY, oldest = INFINITY;
  int oldest_i = 0;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    if (!std::isfinite(stamps[i])) {
      d.result = SyncResult::kMissing;
      d.stream = static_cast<int>(i);
      return d;
    }
    if (stamps[i] > newest) newest = stamps[i];
    if (stamps[i] < oldest) {
      oldest = stamps[i];
      oldest_i = static_cast<int>(i);
    }
  }
  if (!(now - newest <= cfg.max_age_s)) {
    d.result = SyncResult::kStale;
    d.stream = oldest_i;
    return d;
  }
  if (!(newest - oldest <= cfg.max_skew_s)) {
    d.result = SyncResult::kSkew;
    d.stream = oldest_i;
    return d;
  }
  d.stamp = newest;
  return d;
}

void SyncCounts::add(const SyncDecision& d) {
  switch (d.result) {
    case SyncResult::kOk:
      ++used_;
      break;
    case SyncResult::kMissing:
      ++missing_;
      break;
    case SyncResult::kStale:
      ++stale_;
      break;
    case SyncResult::kSkew:
      ++skew_;
      break;
  }
}

std::string SyncCounts::report() const {
  return "used " + std::to_string(used_) + ", skipped " + std::to_string(skipped()) + " (missing " +
         std::to_string(missing_) + ", stale " + std::to_string(stale_) + ", skew " +
         std::to_string(skew_) + ")";
}

}  // namespace gendp::dds
