#pragma once
// Validation of received DDS messages: pure functions of the message and the limits (no DDS
// entities), so a malformed message is rejected, named and counted before anything acts on it.
//
// A Verdict names the reason and the field (and the element index for sequences), e.g.
// "non-finite: steps[12].pose.position". Checks, in this order (the first failure is reported):
//   ActionChunk  arms / horizon as expected and steps = arms * horizon    wrong size
//                header.stamp / execution_start nanosec < 1e9, step period in [1 ms, 1 s] bad value
//                every pose and gripper finite                           non-finite
//                quaternion of unit norm (within the tolerance)          bad value
//                position inside the workspace box                       out of workspace
//                gripper width in [gripper_min, gripper_max]             out of workspace
//                sequence id > the last accepted one (when there is one)  stale sequence
//   Image        encoding, height, width as expected, step = width * bytes per pixel,
//                data length = step * height, little-endian for 16-bit     wrong size / bad value
//   CameraInfo   height, width as expected; K, R, P finite; fx, fy > 0; K[2][2] = 1
//   JointState   position length = dof (velocity, effort: 0 or dof); all finite
//   PoseStamped  finite, unit quaternion (within the tolerance)
// RejectCounts keeps the count per reason and the last rejection, for the nodes' reports.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "platform/dds/dds_types.h"

namespace gendp::dds {

enum class RejectReason : int {
  kWrongSize,
  kNonFinite,
  kOutOfWorkspace,
  kStaleSequence,
  kBadValue,
};
inline constexpr int kNumRejectReasons = 5;
const char* reject_reason_name(RejectReason r);

struct Verdict {
  bool ok = true;
  RejectReason reason = RejectReason::kBadValue;
  const char* field = "";   // static string: no allocation on the receive path
  std::int64_t index = -1;  // element of a sequence, -1 when not a sequence element

  static Verdict accept() { return {}; }
  static Verdict reject(RejectReason r, const char* field, std::int64_t index = -1) {
    return {false, r, field, index};
  }
  // "accepted" or "<reason>: <field>" with the index spliced in after the sequence name.
  std::string describe() const;
};

struct Workspace {
  std::array<double, 3> min = {-0.8, -0.8, -0.05};
  std::array<double, 3> max = {0.8, 0.8, 0.9};
  bool contains(double x, double y, double z) const;
};

struct ChunkLimits {
  int arms = 1;
  int min_horizon = 1, max_horizon = 64;
  Workspace workspace;
  double gripper_min = 0.0, gripper_max = 0.1;  // opening width, m
  double quaternion_tolerance = 1e-3;           // | |q| - 1 |
};

Verdict validate_action_chunk(const ActionChunkMsg& m, const ChunkLimits& limits,
                              std::optional<std::uint64_t> last_accepted_sequence);

struct ImageExpectation {
  std::uint32_t height = 0, width = 0;
  const char* encoding = "rgb8";  // "rgb8" or "16UC1"
};
// Bytes per pixel of an encoding gendp uses (rgb8: 3, 16UC1: 2), 0 for any other.
std::uint32_t bytes_per_pixel(const char* encoding);
Verdict validate_image(const ImageMsg& m, const ImageExpectation& expected);
Verdict validate_camera_info(const CameraInfoMsg& m, std::uint32_t height, std::uint32_t width);
Verdict validate_joint_state(const JointStateMsg& m, std::uint32_t dof);
Verdict validate_pose(const PoseStampedMsg& m, double quaternion_tolerance = 1e-3);

class RejectCounts {
 public:
  // Counts v (accepted or rejected).
  void add(const Verdict& v);
  std::int64_t accepted() const { return accepted_; }
  std::int64_t rejected() const { return rejected_; }
  std::int64_t count(RejectReason r) const { return by_reason_[static_cast<int>(r)]; }
  const Verdict& last_rejection() const { return last_; }
  // "accepted A, rejected R (wrong size W, non-finite N, ...); last: <describe>".
  std::string report() const;

 private:
  std::int64_t accepted_ = 0, rejected_ = 0;
  std::array<std::int64_t, kNumRejectReasons> by_reason_{};
  Verdict last_;
};

}  // namespace gendp::dds
