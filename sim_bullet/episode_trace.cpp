#include "sim_bullet/episode_trace.h"

#include <cstdio>
#include <fstream>

#include "core/init_error.h"

namespace gendp::sim {

TraceRow trace_row(Task& task) {
  const Eigen::Vector3d tcp = task.controller().tcp_pose().translation();
  const BodyPose obj = task.scene().pose(task.objects().front().second);
  return {static_cast<float>(tcp.x()),         static_cast<float>(tcp.y()),
          static_cast<float>(tcp.z()),         static_cast<float>(task.robot().gripper_width()),
          static_cast<float>(obj.position[0]), static_cast<float>(obj.position[1]),
          static_cast<float>(obj.position[2]), task.success() ? 1.0f : 0.0f};
}

void write_trace_csv(const std::string& path, std::span<const TraceRow> rows) {
  std::ofstream f(path);
  f << "step,tcp_x,tcp_y,tcp_z,gripper_width,object_x,object_y,object_z,success\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const TraceRow& r = rows[k];
    char line[256];
    std::snprintf(line, sizeof line, "%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d\n", k + 1, r[0],
                  r[1], r[2], r[3], r[4], r[5], r[6], static_cast<int>(r[7]));
    f << line;
  }
  f.flush();
  if (!f) throw InitError("cannot write the trace '" + path + "'");
}

}  // namespace gendp::sim
