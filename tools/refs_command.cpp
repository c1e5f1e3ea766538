// gendp refs: reference descriptors of a category (spec §3) as an (S, D) float32 .npy, the
// layout of the GenDP authors' sel_feats/<object>.npy.
//   gendp refs from-file --keypoints refs.yaml --out mug.npy
//   gendp refs pick --images a.png b.png c.png d.png --count 3 --out mug.npy
// Images are resized to the backbone input (default 560 x 560, a 40 x 40 patch grid, as the
// authors do) and every click selects the patch under it; a descriptor averages its clicks.
// The backbone comes from --backbone FILE (a config with a `backbone:` section, e.g.
// kind: dinov2; a task config works); without it the colour-pool test backbone is used.
// The backbone's name is printed with the result.
//
// Keypoint file:
//   images: [a.png, b.png, c.png, d.png]      # relative to this file
//   descriptors:
//     - name: handle
//       clicks: [[u, v], [u, v], [u, v], [u, v]]   # pixel (column, row) in image i, in order
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/color_backbone.h"
#include "core/dinov2_config.h"
#include "core/init_error.h"
#include "core/reference_descriptors.h"
#include "platform/field_pictures.h"
#include "platform/yaml_overrides.h"
#include "support/backbone_factory.h"

namespace gendp::tools {
namespace {

struct RefImage {
  std::vector<std::uint8_t> rgb;  // resized to the backbone input
  int height = 0, width = 0;      // original size, for scaling clicks
};

std::vector<RefImage> load_images(const std::vector<std::string>& paths, int h, int w) {
  std::vector<RefImage> out;
  for (const std::string& p : paths) {
    RefImage im;
    std::vector<std::uint8_t> rgb = read_rgb(p, &im.height, &im.width);
    cv::Mat m(im.height, im.width, CV_8UC3, rgb.data()), r;
    cv::resize(m, r, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
    im.rgb.assign(r.data, r.data + r.total() * 3);
    out.push_back(std::move(im));
  }
  return out;
}

// The backbone for h x w reference images with an (h/14, w/14) patch grid (spec §3).
BackboneInstance reference_backbone(const std::string& config, int h, int w, int dim) {
  BackboneInstance b;
  if (config.empty()) {
    b.backbone = std::make_unique<ColorPoolBackbone>(BackboneShape{h, w, h / 14, w / 14, dim});
    return b;
  }
  const BackboneSelection sel = load_backbone_config(config);
  if (sel.kind == "twin-parts") {
    throw InitError(config +
                    ": backbone.kind: twin-parts reads rendered part labels, not "
                    "photos; its references come from the twin's train instances");
  }
  SemanticFieldConfig shape;
  shape.image_height = h;
  shape.image_width = w;
  shape.grid_h = h / 14;
  shape.grid_w = w / 14;
  shape.feature_dim = sel.dinov2 ? sel.dinov2->arch().dim : dim;
  return make_backbone(sel, shape, config);
}

// clicks in original image pixels -> descriptors (and the .npy).
void compute_and_save(const std::vector<RefImage>& images,
                      std::vector<std::vector<DescriptorClick>> clicks, int h, int w, int dim,
                      const std::string& out, const std::string& backbone_config) {
  BackboneInstance instance = reference_backbone(backbone_config, h, w, dim);
  FeatureBackbone& backbone = *instance.backbone;
  std::vector<ColorImageView> views;
  for (const RefImage& im : images) views.push_back({im.rgb.data(), h, w});
  for (std::size_t d = 0; d < clicks.size(); ++d) {
    for (DescriptorClick& k : clicks[d]) {
      if (k.image < 0 || k.image >= static_cast<int>(images.size())) continue;  // reported below
      const RefImage& im = images[k.image];
      if (!(k.u >= 0 && k.v >= 0 && k.u < im.width && k.v < im.height)) {
        throw InitError("refs: descriptor " + std::to_string(d) + ": click (" +
                        std::to_string(k.u) + ", " + std::to_string(k.v) + ") is outside image " +
                        std::to_string(k.image) + " (" + std::to_string(im.width) + "x" +
                        std::to_string(im.height) + ")");
      }
      k.u *= static_cast<double>(w) / images[k.image].width;
      k.v *= static_cast<double>(h) / images[k.image].height;
    }
  }
  const ReferenceDescriptors d = compute_reference_descriptors(backbone, views, clicks);
  save_reference_descriptors(out, d);
  std::printf("wrote %s: (%d, %d) float32, backbone '%s'\n", out.c_str(), d.count, d.dim,
              backbone.name());
}

void from_file(const std::string& path, const std::string& out, int size, int dim,
               const std::string& backbone_config) {
  const YAML::Node root = load_yaml_file(path);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (!root["images"] || !root["images"].IsSequence()) {
    throw InitError("keypoints '" + path + "': 'images' must be a list of image files");
  }
  std::vector<std::string> paths;
  for (const auto& n : root["images"]) paths.push_back((dir / n.as<std::string>()).string());
  if (!root["descriptors"] || !root["descriptors"].IsSequence() ||
      root["descriptors"].size() == 0) {
    throw InitError("keypoints '" + path + "': 'descriptors' must list at least one descriptor");
  }
  std::vector<std::vector<DescriptorClick>> clicks;
  for (std::size_t d = 0; d < root["descriptors"].size(); ++d) {
    const YAML::Node c = root["descriptors"][d]["clicks"];
    const std::string at = "keypoints '" + path + "': descriptors[" + std::to_string(d) + "]";
    if (!c || !c.IsSequence() || c.size() != paths.size()) {
      throw InitError(at + ": 'clicks' must hold one [u, v] per image (" +
                      std::to_string(paths.size()) + ")");
    }
    std::vector<DescriptorClick> list;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c[i].IsSequence() || c[i].size() != 2)
        throw InitError(at + ": click " + std::to_string(i) + " is not [u, v]");
      list.push_back({static_cast<int>(i), c[i][0].as<double>(), c[i][1].as<double>()});
    }
    clicks.push_back(std::move(list));
  }
  compute_and_save(load_images(paths, size, size), clicks, size, size, dim, out, backbone_config);
}

struct ClickState {
  bool done = false;
  int u = 0, v = 0;
};

void pick(const std::vector<std::string>& paths, int count, const std::string& out, int size,
          int dim, const std::string& backbone_config) {
  const std::vector<RefImage> images = load_images(paths, size, size);
  std::vector<std::vector<DescriptorClick>> clicks(count);
  const std::string window = "gendp refs pick";
  cv::namedWindow(window, cv::WINDOW_AUTOSIZE);
  ClickState state;
  cv::setMouseCallback(
      window,
      [](int event, int x, int y, int, void* p) {
        auto* s = static_cast<ClickState*>(p);
        if (event == cv::EVENT_LBUTTONDOWN) {
          s->u = x;
          s->v = y;
          s->done = true;
        }
      },
      &state);
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "images" << YAML::Value << YAML::Flow << paths;
  y << YAML::Key << "descriptors" << YAML::Value << YAML::BeginSeq;
  for (int d = 0; d < count; ++d) {
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << "descriptor" + std::to_string(d);
    y << YAML::Key << "clicks" << YAML::Value << YAML::BeginSeq;
    for (std::size_t i = 0; i < paths.size(); ++i) {
      const cv::Mat shown = cv::imread(paths[i], cv::IMREAD_COLOR);
      if (shown.empty()) throw std::runtime_error("cannot read image '" + paths[i] + "'");
      cv::setWindowTitle(window, "descriptor " + std::to_string(d) + " of " +
                                     std::to_string(count) + ": click the keypoint in image " +
                                     std::to_string(i) + " (Esc aborts)");
      cv::imshow(window, shown);
      state.done = false;
      while (!state.done) {
        if (cv::waitKey(30) == 27) throw std::runtime_error("refs pick: aborted");
      }
      clicks[d].push_back(
          {static_cast<int>(i), static_cast<double>(state.u), static_cast<double>(state.v)});
      y << YAML::Flow << std::vector<int>{state.u, state.v};
    }
    y << YAML::EndSeq << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  cv::destroyWindow(window);
  const std::string keypoints = out + ".keypoints.yaml";
  std::ofstream(keypoints) << y.c_str() << "\n";
  std::printf("wrote %s (replay with gendp refs from-file; image paths as given)\n",
              keypoints.c_str());
  compute_and_save(images, clicks, size, size, dim, out, backbone_config);
}

}  // namespace

void register_refs_command(CLI::App& app) {
  auto* refs =
      app.add_subcommand("refs", "Reference descriptors (S, D) .npy from clicked keypoints");
  refs->require_subcommand(1);
  static int size = 560, dim = 64;
  static std::string backbone_config;

  auto* file = refs->add_subcommand("from-file", "Headless: keypoints from a YAML list");
  static std::string keypoints, file_out;
  file->add_option("--keypoints", keypoints, "keypoint YAML file")->required();
  file->add_option("--out", file_out, "output .npy")->required();
  file->add_option("--size", size, "backbone input size (square, multiple of 14)");
  file->add_option("--feature-dim", dim, "D of the colour-pool backbone");
  file->add_option("--backbone", backbone_config,
                   "config file with a backbone: section (e.g. kind: dinov2); default: the "
                   "colour-pool test backbone");
  file->callback([] { from_file(keypoints, file_out, size, dim, backbone_config); });

  auto* pk =
      refs->add_subcommand("pick", "Click one keypoint per image per descriptor (OpenCV window)");
  static std::vector<std::string> images;
  static int count = 3;
  static std::string pick_out;
  pk->add_option("--images", images, "reference images (the authors use 4)")->required();
  pk->add_option("--count", count, "number of descriptors S");
  pk->add_option("--out", pick_out, "output .npy")->required();
  pk->add_option("--size", size, "backbone input size (square, multiple of 14)");
  pk->add_option("--feature-dim", dim, "D of the colour-pool backbone");
  pk->add_option("--backbone", backbone_config,
                 "config file with a backbone: section (e.g. kind: dinov2)");
  pk->callback([] { pick(images, count, pick_out, size, dim, backbone_config); });
}

}  // namespace gendp::tools
