#pragma once
// Which views of one instant the policy may use: pure decision on the latest stamp of every
// stream it needs (colour, depth, ... of every view), on one clock.
//   missing  a stream has never been received (stamp NaN)
//   stale    the newest stamp is older than now - max_age_s
//   skew     newest - oldest stamp > max_skew_s (the views are not of one instant)
// A step that is not kOk is skipped (the policy does not run on it) and counted.
#include <cstdint>
#include <span>
#include <string>

namespace gendp::dds {

struct ViewSyncConfig {
  double max_skew_s = 0.02;  // views further apart are not one instant
  double max_age_s = 0.25;   // newest view older than this is not used
};

enum class SyncResult { kOk, kMissing, kStale, kSkew };

struct SyncDecision {
  SyncResult result = SyncResult::kOk;
  int stream = -1;     // the stream at fault (missing: the first missing; skew: the oldest)
  double stamp = 0.0;  // the instant of the set (the newest stamp) when kOk
};

SyncDecision check_views(std::span<const double> stamps, double now, const ViewSyncConfig& cfg);

class SyncCounts {
 public:
  void add(const SyncDecision& d);
  std::int64_t used() const { return used_; }
  std::int64_t skipped() const { return missing_ + stale_ + skew_; }
  std::int64_t missing() const { return missing_; }
  std::int64_t stale() const { return stale_; }
  std::int64_t skew() const { return skew_; }
  std::string report() const;  // "used U, skipped S (missing M, stale A, skew K)"

 private:
  std::int64_t used_ = 0, missing_ = 0, stale_ = 0, skew_ = 0;
};

}  // namespace gendp::dds
