#include "platform/dds/dds_types.h"

#include <cmath>

namespace gendp::dds {

std::string image_topic(const std::string& view, ImageStream stream) {
  switch (stream) {
    case ImageStream::kColor:
      return "rt/" + view + "/color/image_raw";
    case ImageStream::kDepth:
      return "rt/" + view + "/depth/image_raw";
    case ImageStream::kPartLabel:
      return "rt/" + view + "/part_label/image_raw";
    case ImageStream::kInstanceLabel:
      return "rt/" + view + "/instance_label/image_raw";
  }
  return "rt/" + view + "/unknown";
}

std::string camera_info_topic(const std::string& view) {
  return "rt/" + view + "/color/camera_info";
}
std::string camera_pose_topic(const std::string& view) {
  return "rt/" + view + "/pose";
}

TimeMsg to_time_msg(double seconds) {
  TimeMsg t{};
  const double s = std::floor(seconds);
  t.sec = static_cast<std::int32_t>(s);
  auto ns = static_cast<std::int64_t>(std::llround((seconds - s) * 1e9));
  if (ns >= 1000000000) {
    ns -= 1000000000;
    ++t.sec;
  }
  t.nanosec = static_cast<std::uint32_t>(ns);
  return t;
}

double to_seconds(const TimeMsg& t) {
  return static_cast<double>(t.sec) + 1e-9 * t.nanosec;
}

}  // namespace gendp::dds
