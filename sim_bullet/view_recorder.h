#pragma once
// Renders the twin's camera rig each policy step and records the frames in the episode
// layout (platform/episode_file.h): per view colour, depth (with the optional noise), and
// the intrinsic / extrinsic matrices exactly as the cameras define them.
//
//   ViewRecorder rec(make_camera_rig(), RasterizerConfig{});
//   rec.begin(episode);                     // adds one EpisodeView per camera
//   each step: rec.record(scene, lighting, episode);   // appends one frame to every view
//   episode.frames = rec.frames();  (the caller fills the robot datasets)
//
// The latest frame's label images stay available (latest(v)) for the twin-parts backbone.
// Depth-noise streams are frame * views + view, so a seed fixes every frame's noise.
#include <cstdint>
#include <vector>

#include "platform/episode_file.h"
#include "sim_bullet/camera_rig.h"
#include "sim_bullet/rasterizer.h"

namespace gendp::sim {

class ViewRecorder {
 public:
  // Throws InitError if there are no cameras, their sizes differ, or names repeat.
  ViewRecorder(std::vector<CameraModel> cameras, RasterizerConfig config = {});

  const std::vector<CameraModel>& cameras() const { return cameras_; }
  // Sets episode height/width and adds one empty view per camera (InitError if the episode
  // already has views).
  void begin(Episode& episode);
  // Renders every camera and appends the frame to the episode's views (those begin() added).
  void record(const Scene& scene, const Lighting& lighting, Episode& episode);
  // Appends the latest rendered frame (render() or record()) to the episode's views.
  void append_latest(Episode& episode);
  // Renders without recording (e.g. observation only), updating latest().
  void render(const Scene& scene, const Lighting& lighting);
  std::int64_t frames() const { return frames_; }
  // Starts the depth-noise streams (and the frame count) again from 0: a new episode renders
  // the same noise whatever came before.
  void restart() {
    rendered_ = 0;
    frames_ = 0;
  }
  const RenderedView& latest(std::size_t view) const { return latest_.at(view); }

 private:
  std::vector<CameraModel> cameras_;
  Rasterizer raster_;
  std::vector<RenderedView> latest_;
  std::int64_t frames_ = 0;
  std::int64_t rendered_ = 0;
};

}  // namespace gendp::sim
