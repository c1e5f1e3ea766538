#include "sim_bullet/view_recorder.h"

#include <set>
#include <string>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

RasterizerConfig sized(RasterizerConfig c, const std::vector<CameraModel>& cams) {
  if (cams.empty()) throw InitError("view recorder: no cameras");
  c.height = cams[0].height;
  c.width = cams[0].width;
  std::set<std::string> names;
  for (const CameraModel& cam : cams) {
    if (cam.height != c.height || cam.width != c.width)
      throw InitError("view recorder: camera '" + cam.name + "' is " + std::to_string(cam.height) +
                      "x" + std::to_string(cam.width) + ", the others " + std::to_string(c.height) +
                      "x" + std::to_string(c.width));
    if (!names.insert(cam.name).second)
      throw InitError("view recorder: camera '" + cam.name + "' twice");
  }
  return c;
}

}  // namespace

ViewRecorder::ViewRecorder(std::vector<CameraModel> cameras, RasterizerConfig config)
    : cameras_(std::move(cameras)), raster_(sized(config, cameras_)) {
  for (std::size_t i = 0; i < cameras_.size(); ++i)
    latest_.emplace_back(cameras_[i].height, cameras_[i].width);
}

void ViewRecorder::begin(Episode& e) {
  if (!e.views.empty()) throw InitError("view recorder: the episode already has views");
  e.height = cameras_[0].height;
  e.width = cameras_[0].width;
  for (const CameraModel& cam : cameras_) {
    EpisodeView v;
    v.name = cam.name;
    e.views.push_back(std::move(v));
  }
  frames_ = 0;
}

void ViewRecorder::render(const Scene& scene, const Lighting& lighting) {
  const auto n = static_cast<std::uint64_t>(cameras_.size());
  for (std::size_t v = 0; v < cameras_.size(); ++v)
    raster_.render(scene, cameras_[v], lighting, latest_[v].outputs(),
                   static_cast<std::uint64_t>(rendered_) * n + v);
  ++rendered_;
}

void ViewRecorder::record(const Scene& scene, const Lighting& lighting, Episode& e) {
  if (e.views.size() != cameras_.size())
    throw InitError("view recorder: record() on an episode that begin() did not set up");
  render(scene, lighting);
  append_latest(e);
}

void ViewRecorder::append_latest(Episode& e) {
  if (e.views.size() != cameras_.size())
    throw InitError("view recorder: a frame appended to an episode that begin() did not set up");
  if (rendered_ == 0) throw InitError("view recorder: a frame appended before any render");
  for (std::size_t v = 0; v < cameras_.size(); ++v) {
    EpisodeView& ev = e.views[v];
    const RenderedView& r = latest_[v];
    ev.color.insert(ev.color.end(), r.rgb.begin(), r.rgb.end());
    ev.depth.insert(ev.depth.end(), r.depth_mm.begin(), r.depth_mm.end());
    // The labels travel with simulated episodes: the twin-parts backbone reads them when
    // training recomputes the fields.
    ev.part_labels.insert(ev.part_labels.end(), r.part.begin(), r.part.end());
    ev.instance_labels.insert(ev.instance_labels.end(), r.instance.begin(), r.instance.end());
    const auto k = cameras_[v].intrinsic_matrix();
    const auto x = cameras_[v].extrinsic_matrix();
    ev.intrinsic.insert(ev.intrinsic.end(), k.begin(), k.end());
    ev.extrinsic.insert(ev.extrinsic.end(), x.begin(), x.end());
  }
  ++frames_;
}

}  // namespace gendp::sim
