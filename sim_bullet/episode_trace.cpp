#include "sim_bullet/episode_trace.h"

#include <cstdio>
#include <fstream>

#include <Eigen/Geometry>

#include "core/init_error.h"

namespace gendp::sim {

namespace {

// q and -q are the same turn; w >= 0 picks one so that traces compare column by column.
Eigen::Quaterniond canonical(Eigen::Quaterniond q) {
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

}  // namespace

TraceRow trace_row(Task& task) {
  const Eigen::Isometry3d tcp_pose = task.controller().tcp_pose();
  const Eigen::Vector3d tcp = tcp_pose.translation();
  const Eigen::Quaterniond tq = canonical(Eigen::Quaterniond(tcp_pose.linear()));
  const BodyPose obj = task.scene().pose(task.objects().front().second);
  const auto& o = obj.orientation_xyzw;
  const Eigen::Quaterniond oq = canonical(Eigen::Quaterniond(o[3], o[0], o[1], o[2]));
  auto f = [](double v) { return static_cast<float>(v); };
  return {
      f(tcp.x()),         f(tcp.y()),         f(tcp.z()),         f(task.robot().gripper_width()),
      f(obj.position[0]), f(obj.position[1]), f(obj.position[2]), task.success() ? 1.0f : 0.0f,
      f(oq.x()),          f(oq.y()),          f(oq.z()),          f(oq.w()),
      f(tq.x()),          f(tq.y()),          f(tq.z()),          f(tq.w())};
}

void write_trace_csv(const std::string& path, std::span<const TraceRow> rows) {
  std::ofstream f(path);
  f << "step,tcp_x,tcp_y,tcp_z,gripper_width,object_x,object_y,object_z,success,"
       "object_qx,object_qy,object_qz,object_qw,tcp_qx,tcp_qy,tcp_qz,tcp_qw\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const TraceRow& r = rows[k];
    char line[384];
    std::snprintf(line, sizeof line,
                  "%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
                  "%.5f\n",
                  k + 1, r[0], r[1], r[2], r[3], r[4], r[5], r[6], static_cast<int>(r[7]), r[8],
                  r[9], r[10], r[11], r[12], r[13], r[14], r[15]);
    f << line;
  }
  f.flush();
  if (!f) throw InitError("cannot write the trace '" + path + "'");
}

}  // namespace gendp::sim
