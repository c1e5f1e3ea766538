#pragma once
// The twin's camera side of one episode: the render scene of a task (the table top, the
// robot's visual meshes posed by the simulated link poses, the task's object meshes with
// colours jittered per seed by sim::jitter_colours), the seed's lighting (sim::jitter_lighting
// of the default) and the camera rig behind a sim::ViewRecorder.
//
//   TwinCameras cams(urdf, rig, raster);
//   cams.begin_episode(task, seed);        // after task.reset(seed)
//   each step: cams.record(task, episode)  // oracle demonstrations (episode layout)
//          or: cams.render(task)           // closed-loop evaluation: read latest(v)
//
// Everything is a function of (task, seed), so a seed renders bit-identical frames.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "platform/episode_file.h"
#include "sim_bullet/camera_rig.h"
#include "sim_bullet/rasterizer.h"
#include "sim_bullet/task.h"
#include "sim_bullet/view_recorder.h"

namespace gendp::sim {

class TwinCameras {
 public:
  // robot_urdf: the robot whose <visual> meshes are drawn. InitError on a bad rig or URDF.
  TwinCameras(const std::string& robot_urdf, const CameraRigConfig& rig,
              const RasterizerConfig& raster);

  // Rebuilds the scene's object meshes and lighting for the task's current episode.
  void begin_episode(const Task& task, std::uint64_t seed);
  // Poses the robot links and objects as the task has them now, then renders every camera.
  void render(const Task& task);
  // render() and append the frame to the episode's views (begin_recording() first).
  void record(const Task& task, Episode& episode);
  void begin_recording(Episode& episode) { recorder_.begin(episode); }
  // Append the last render() to the episode's views (begin_recording() first).
  void append_latest(Episode& episode) { recorder_.append_latest(episode); }

  const std::vector<CameraModel>& cameras() const { return recorder_.cameras(); }
  const RenderedView& latest(std::size_t view) const { return recorder_.latest(view); }
  std::int64_t recorded_frames() const { return recorder_.frames(); }

 private:
  void pose(const Task& task);

  ViewRecorder recorder_;
  std::vector<std::pair<int, TriangleMesh>> robot_meshes_;  // (index in robot_links_, mesh)
  std::vector<std::string> robot_links_;
  TriangleMesh table_;
  std::vector<TriangleMesh> object_meshes_;
  Scene scene_;
  Lighting lighting_;
  std::size_t robot_first_ = 0, objects_first_ = 0;
};

}  // namespace gendp::sim
