#include "platform/dds/message_validation.h"

#include <cmath>
#include <cstring>

namespace gendp::dds {

namespace {

bool finite(double v) {
  return std::isfinite(v);
}

bool stamp_ok(const TimeMsg& t) {
  return t.nanosec < 1000000000u;
}

bool unit_quaternion(const geometry_msgs_msg_dds__Quaternion_& q, double tol) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return std::abs(n - 1.0) <= tol;
}

bool pose_finite(const geometry_msgs_msg_dds__Pose_& p) {
  return finite(p.position.x) && finite(p.position.y) && finite(p.position.z) &&
         finite(p.orientation.x) && finite(p.orientation.y) && finite(p.orientation.z) &&
         finite(p.orientation.w);
}

bool same(const char* a, const char* b) {
  return a != nullptr && std::strcmp(a, b) == 0;
}

template <typename Seq>
bool seq_ok(const Seq& s, std::uint32_t n) {
  return s._length == n && (n == 0 || s._buffer != nullptr);
}

}  // namespace

const char* reject_reason_name(RejectReason r) {
  switch (r) {
    case RejectReason::kWrongSize:
      return "wrong size";
    case RejectReason::kNonFinite:
      return "non-finite";
    case RejectReason::kOutOfWorkspace:
      return "out of workspace";
    case RejectReason::kStaleSequence:
      return "stale sequence";
    case RejectReason::kBadValue:
      return "bad value";
  }
  return "?";
}

std::string Verdict::describe() const {
  if (ok) return "accepted";
  std::string f = field;
  if (index >= 0) {
    const auto dot = f.find('.');
    std::string idx(1, '[');  // (built in steps: GCC 12 warns falsely on "[" + string)
    idx += std::to_string(index);
    idx += ']';
    f = dot == std::string::npos ? f + idx : f.substr(0, dot) + idx + f.substr(dot);
  }
  return std::string(reject_reason_name(reason)) + ": " + f;
}

bool Workspace::contains(double x, double y, double z) const {
  return x >= min[0] && x <= max[0] && y >= min[1] && y <= max[1] && z >= min[2] && z <= max[2];
}

Verdict validate_action_chunk(const ActionChunkMsg& m, const ChunkLimits& lim,
                              std::optional<std::uint64_t> last) {
  using R = RejectReason;
  if (m.arms != static_cast<std::uint32_t>(lim.arms)) return Verdict::reject(R::kWrongSize, "arms");
  if (m.horizon < static_cast<std::uint32_t>(lim.min_horizon) ||
      m.horizon > static_cast<std::uint32_t>(lim.max_horizon)) {
    return Verdict::reject(R::kWrongSize, "horizon");
  }
  if (!seq_ok(m.steps, m.arms * m.horizon)) return Verdict::reject(R::kWrongSize, "steps");
  if (!stamp_ok(m.header.stamp)) return Verdict::reject(R::kBadValue, "header.stamp.nanosec");
  if (!stamp_ok(m.execution_start)) return Verdict::reject(R::kBadValue, "execution_start.nanosec");
  if (m.step_period_ns < 1000000u || m.step_period_ns > 1000000000u) {
    return Verdict::reject(R::kBadValue, "step_period_ns");
  }
  for (std::uint32_t i = 0; i < m.steps._length; ++i) {
    const ArmStepMsg& s = m.steps._buffer[i];
    if (!finite(s.pose.position.x) || !finite(s.pose.position.y) || !finite(s.pose.position.z)) {
      return Verdict::reject(R::kNonFinite, "steps.pose.position", i);
    }
    if (!pose_finite(s.pose)) return Verdict::reject(R::kNonFinite, "steps.pose.orientation", i);
    if (!finite(s.gripper)) return Verdict::reject(R::kNonFinite, "steps.gripper", i);
  }
  for (std::uint32_t i = 0; i < m.steps._length; ++i) {
    const ArmStepMsg& s = m.steps._buffer[i];
    if (!unit_quaternion(s.pose.orientation, lim.quaternion_tolerance)) {
      return Verdict::reject(R::kBadValue, "steps.pose.orientation", i);
    }
    if (!lim.workspace.contains(s.pose.position.x, s.pose.position.y, s.pose.position.z)) {
      return Verdict::reject(R::kOutOfWorkspace, "steps.pose.position", i);
    }
    if (s.gripper < lim.gripper_min || s.gripper > lim.gripper_max) {
      return Verdict::reject(R::kOutOfWorkspace, "steps.gripper", i);
    }
  }
  if (last && m.sequence_id <= *last) return Verdict::reject(R::kStaleSequence, "sequence_id");
  return Verdict::accept();
}

std::uint32_t bytes_per_pixel(const char* encoding) {
  if (same(encoding, "rgb8")) return 3;
  if (same(encoding, "16UC1")) return 2;
  return 0;
}

Verdict validate_image(const ImageMsg& m, const ImageExpectation& e) {
  using R = RejectReason;
  if (!same(m.encoding, e.encoding)) return Verdict::reject(R::kBadValue, "encoding");
  if (m.height != e.height) return Verdict::reject(R::kWrongSize, "height");
  if (m.width != e.width) return Verdict::reject(R::kWrongSize, "width");
  const std::uint32_t bpp = bytes_per_pixel(e.encoding);
  if (bpp == 0) return Verdict::reject(R::kBadValue, "encoding");
  if (m.step != m.width * bpp) return Verdict::reject(R::kWrongSize, "step");
  if (!seq_ok(m.data, m.step * m.height)) return Verdict::reject(R::kWrongSize, "data");
  if (bpp == 2 && m.is_bigendian != 0) return Verdict::reject(R::kBadValue, "is_bigendian");
  if (!stamp_ok(m.header.stamp)) return Verdict::reject(R::kBadValue, "header.stamp.nanosec");
  return Verdict::accept();
}

Verdict validate_camera_info(const CameraInfoMsg& m, std::uint32_t height, std::uint32_t width) {
  using R = RejectReason;
  if (m.height != height) return Verdict::reject(R::kWrongSize, "height");
  if (m.width != width) return Verdict::reject(R::kWrongSize, "width");
  for (int i = 0; i < 9; ++i) {
    if (!finite(m.k[i])) return Verdict::reject(R::kNonFinite, "k", i);
  }
  for (int i = 0; i < 9; ++i) {
    if (!finite(m.r[i])) return Verdict::reject(R::kNonFinite, "r", i);
  }
  for (int i = 0; i < 12; ++i) {
    if (!finite(m.p[i])) return Verdict::reject(R::kNonFinite, "p", i);
  }
  if (!(m.k[0] > 0.0)) return Verdict::reject(R::kBadValue, "k", 0);
  if (!(m.k[4] > 0.0)) return Verdict::reject(R::kBadValue, "k", 4);
  if (m.k[8] != 1.0) return Verdict::reject(R::kBadValue, "k", 8);
  if (!stamp_ok(m.header.stamp)) return Verdict::reject(R::kBadValue, "header.stamp.nanosec");
  return Verdict::accept();
}

Verdict validate_joint_state(const JointStateMsg& m, std::uint32_t dof) {
  using R = RejectReason;
  if (!seq_ok(m.position, dof)) return Verdict::reject(R::kWrongSize, "position");
  if (m.velocity._length != 0 && !seq_ok(m.velocity, dof)) {
    return Verdict::reject(R::kWrongSize, "velocity");
  }
  if (m.effort._length != 0 && !seq_ok(m.effort, dof))
    return Verdict::reject(R::kWrongSize, "effort");
  for (std::uint32_t i = 0; i < dof; ++i) {
    if (!finite(m.position._buffer[i])) return Verdict::reject(R::kNonFinite, "position", i);
  }
  for (std::uint32_t i = 0; i < m.velocity._length; ++i) {
    if (!finite(m.velocity._buffer[i])) return Verdict::reject(R::kNonFinite, "velocity", i);
  }
  if (!stamp_ok(m.header.stamp)) return Verdict::reject(R::kBadValue, "header.stamp.nanosec");
  return Verdict::accept();
}

Verdict validate_pose(const PoseStampedMsg& m, double tol) {
  using R = RejectReason;
  if (!finite(m.pose.position.x) || !finite(m.pose.position.y) || !finite(m.pose.position.z)) {
    return Verdict::reject(R::kNonFinite, "pose.position");
  }
  if (!pose_finite(m.pose)) return Verdict::reject(R::kNonFinite, "pose.orientation");
  if (!unit_quaternion(m.pose.orientation, tol)) {
    return Verdict::reject(R::kBadValue, "pose.orientation");
  }
  if (!stamp_ok(m.header.stamp)) return Verdict::reject(R::kBadValue, "header.stamp.nanosec");
  return Verdict::accept();
}

void RejectCounts::add(const Verdict& v) {
  if (v.ok) {
    ++accepted_;
    return;
  }
  ++rejected_;
  ++by_reason_[static_cast<int>(v.reason)];
  last_ = v;
}

std::string RejectCounts::report() const {
  std::string s =
      "accepted " + std::to_string(accepted_) + ", rejected " + std::to_string(rejected_);
  if (rejected_ > 0) {
    s += " (";
    bool first = true;
    for (int r = 0; r < kNumRejectReasons; ++r) {
      if (by_reason_[r] == 0) continue;
      if (!first) s += ", ";
      s += std::string(reject_reason_name(static_cast<RejectReason>(r))) + " " +
           std::to_string(by_reason_[r]);
      first = false;
    }
    s += "); last: " + last_.describe();
  }
  return s;
}

}  // namespace gendp::dds
