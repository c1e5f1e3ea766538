// gendp viz episode --file episode_3.hdf5 --view left_top_view --out ep3.mp4 [--depth] [--fps 10]
// One episode's frames from one view as a video (colour, or colour | depth side by side).
// Falls back to numbered PNG frames in <out without extension>_frames/ when OpenCV has no
// MP4 encoder. Registered under `viz` (tools/viz_command.cpp registers before sim/).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <string>

#include "core/init_error.h"
#include "platform/episode_file.h"
#include "platform/field_pictures.h"

namespace gendp::tools {
namespace {

struct VizEpisodeArgs {
  std::string file, view, out;
  bool depth = false;
  double fps = 10.0;
};

void run_viz_episode(const VizEpisodeArgs& a) {
  const Episode e = read_episode(a.file, {a.view});
  const EpisodeView* v = e.view(a.view);
  if (!v) throw InitError(a.file + ": no view '" + a.view + "'");
  if (!(a.fps > 0 && a.fps <= 240)) throw InitError("--fps must be in (0, 240]");
  const std::size_t px = std::size_t(e.height) * e.width;
  auto frame = [&](std::int64_t t) {
    const cv::Mat c = color_picture({v->color.data() + t * px * 3, e.height, e.width});
    if (!a.depth) return c;
    const cv::Mat d = depth_picture({v->depth.data() + t * px, e.height, e.width});
    return tile_pictures({c, d}, 2);
  };
  const cv::Mat first = frame(0);
  cv::VideoWriter video;
  video.open(a.out, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), a.fps, first.size(), true);
  if (video.isOpened()) {
    for (std::int64_t t = 0; t < e.frames; ++t) video.write(frame(t));
    video.release();
    std::printf("wrote %s (%lld frames of %s, %.0f fps)\n", a.out.c_str(),
                static_cast<long long>(e.frames), a.view.c_str(), a.fps);
    return;
  }
  const std::filesystem::path dir =
      std::filesystem::path(a.out).replace_extension("").string() + "_frames";
  std::filesystem::create_directories(dir);
  for (std::int64_t t = 0; t < e.frames; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05lld.png", static_cast<long long>(t));
    write_png((dir / name).string(), frame(t));
  }
  std::printf("no MP4 encoder available: wrote %lld PNG frames to %s\n",
              static_cast<long long>(e.frames), dir.string().c_str());
}

}  // namespace

void add_viz_episode_options(CLI::App* cmd) {
  auto args = std::make_shared<VizEpisodeArgs>();
  cmd->add_option("--file", args->file, "episode file (HDF5, spec layout)")->required();
  cmd->add_option("--view", args->view, "view name, e.g. left_top_view")->required();
  cmd->add_option("--out", args->out, "output video (.mp4)")->required();
  cmd->add_flag("--depth", args->depth, "colour | depth side by side");
  cmd->add_option("--fps", args->fps, "frames per second (default 10, the policy rate)");
  cmd->callback([args] { run_viz_episode(*args); });
}

void register_viz_episode_command(CLI::App& app) {
  add_viz_episode_options(app.get_subcommand("viz")->add_subcommand(
      "episode", "One episode's frames from one view as an MP4"));
}

}  // namespace gendp::tools
