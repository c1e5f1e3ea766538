#pragma once
// The arm side's watchdog: the arm holds position when no valid action chunk has arrived for
// timeout_s (200 ms by default). Times are seconds on the caller's monotonic clock. Before
// the first valid chunk the watchdog is expired (the arm starts holding).
namespace gendp::dds {

class ArmWatchdog {
 public:
  explicit ArmWatchdog(double timeout_s = 0.2) : timeout_s_(timeout_s) {}
  void valid_chunk(double now) {
    last_ = now;
    any_ = true;
  }
  bool expired(double now) const { return !any_ || now - last_ > timeout_s_; }
  bool any() const { return any_; }
  double last_valid() const { return last_; }
  double timeout_s() const { return timeout_s_; }

 private:
  double timeout_s_;
  double last_ = 0.0;
  bool any_ = false;
};

}  // namespace gendp::dds
