#include "support/field_scene_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/color_backbone.h"
#include "core/init_error.h"
#include "core/npy.h"
#include "platform/field_pictures.h"
#include "platform/yaml_overrides.h"
#include "tests/support/field_scene.h"

namespace gendp::tools {
namespace {

template <std::size_t N>
std::array<double, N> matrix(const YAML::Node& node, int rows, const std::string& where) {
  std::array<double, N> m{};
  if (!node || !node.IsSequence() || static_cast<int>(node.size()) != rows) {
    throw InitError(where + ": expected " + std::to_string(rows) + " rows");
  }
  const int cols = static_cast<int>(N) / rows;
  for (int i = 0; i < rows; ++i) {
    if (!node[i].IsSequence() || static_cast<int>(node[i].size()) != cols) {
      throw InitError(where + ": row " + std::to_string(i) + " must have " + std::to_string(cols) +
                      " numbers");
    }
    for (int j = 0; j < cols; ++j) m[i * cols + j] = node[i][j].as<double>();
  }
  return m;
}

void load_points(const std::string& path, const std::string& key, std::vector<float>* x,
                 std::vector<float>* y, std::vector<float>* z) {
  const NpyArray a = read_npy_f32(path);
  if (a.shape.size() != 2 || a.shape[1] != 3) {
    throw InitError("scene key '" + key + "': '" + path + "' must be an (M, 3) array");
  }
  for (std::int64_t i = 0; i < a.shape[0]; ++i) {
    x->push_back(a.data[i * 3]);
    y->push_back(a.data[i * 3 + 1]);
    z->push_back(a.data[i * 3 + 2]);
  }
}

}  // namespace

FieldSceneFile load_field_scene(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const auto rel = [&](const YAML::Node& n) { return (dir / n.as<std::string>()).string(); };
  const std::string where = "scene '" + path + "'";
  FieldSceneFile s;
  const std::string task = root["task"] ? root["task"].as<std::string>() : "hang_mug";
  if (task == "hang_mug") {
    s.config = hang_mug_field_config();
  } else if (task == "pencil") {
    s.config = pencil_field_config();
  } else {
    throw InitError(where + ": task '" + task + "' is not hang_mug or pencil");
  }
  const int dim = root["feature_dim"] ? root["feature_dim"].as<int>() : 64;
  const double ratio = root["resize_ratio"] ? root["resize_ratio"].as<double>() : 1.0;
  if (!root["views"] || !root["views"].IsSequence() || root["views"].size() == 0) {
    throw InitError(where + ": 'views' must list at least one view");
  }
  s.config.views.clear();
  for (std::size_t i = 0; i < root["views"].size(); ++i) {
    const YAML::Node v = root["views"][i];
    const std::string vw = where + " views[" + std::to_string(i) + "]";
    if (!v["name"] || !v["color"] || !v["depth"] || !v["intrinsic"] || !v["extrinsic"]) {
      throw InitError(vw + ": needs name, color, depth, intrinsic and extrinsic");
    }
    SceneView view;
    view.name = v["name"].as<std::string>();
    int ch, cw, dh, dw;
    std::vector<std::uint8_t> rgb = read_rgb(rel(v["color"]), &ch, &cw);
    std::vector<std::uint16_t> depth = read_depth_png(rel(v["depth"]), &dh, &dw);
    if (ch != dh || cw != dw) throw InitError(vw + ": colour and depth sizes differ");
    view.camera =
        CameraModel::make(view.name, matrix<9>(v["intrinsic"], 3, vw + " intrinsic"),
                          matrix<16>(v["extrinsic"], 4, vw + " extrinsic"), cw, ch, ratio);
    view.height = view.camera.height;
    view.width = view.camera.width;
    if (ratio != 1.0) {  // nearest neighbour, colour and depth (spec §1.1)
      cv::Mat c(ch, cw, CV_8UC3, rgb.data()), d(dh, dw, CV_16UC1, depth.data()), cr, dr;
      cv::resize(c, cr, cv::Size(view.width, view.height), 0, 0, cv::INTER_NEAREST);
      cv::resize(d, dr, cv::Size(view.width, view.height), 0, 0, cv::INTER_NEAREST);
      rgb.assign(cr.data, cr.data + cr.total() * 3);
      depth.assign(dr.ptr<std::uint16_t>(), dr.ptr<std::uint16_t>() + dr.total());
    }
    view.rgb = std::move(rgb);
    view.depth = std::move(depth);
    if (!s.views.empty() && (view.height != s.views[0].height || view.width != s.views[0].width)) {
      throw InitError(vw + ": all views must have the same size");
    }
    s.config.views.push_back(view.name);
    s.views.push_back(std::move(view));
  }
  s.config.image_height = s.views[0].height;
  s.config.image_width = s.views[0].width;
  s.config.grid_h = s.config.image_height / 10;
  s.config.grid_w = s.config.image_width / 10;
  s.config.feature_dim = dim;
  s.config.num_semantic = 0;
  if (root["reference_descriptors"]) {
    const std::string p = rel(root["reference_descriptors"]);
    const NpyArray a = read_npy_f32(p);
    if (a.shape.size() != 2) throw InitError(where + ": reference descriptors must be (S, D)");
    s.refs = load_reference_descriptors(p, static_cast<int>(a.shape[0]), dim);
    s.config.num_semantic = s.refs.count;
  }
  if (root["gripper_points"]) {
    load_points(rel(root["gripper_points"]), "gripper_points", &s.gripper_x, &s.gripper_y,
                &s.gripper_z);
  }
  s.config.num_gripper_points = static_cast<int>(s.gripper_x.size());
  if (root["robot_cloud"]) {
    load_points(rel(root["robot_cloud"]), "robot_cloud", &s.robot_x, &s.robot_y, &s.robot_z);
  }
  s.config.validate();
  return s;
}

std::string write_demo_scene(const std::string& dir, int feature_dim) {
  std::filesystem::create_directories(dir);
  test::FieldScene scene;
  scene.width = 320;
  scene.height = 240;
  scene.fx = scene.fy = 300;
  scene.cx = 159.5;
  scene.cy = 119.5;
  scene.eyes = {{-0.6, -0.5, 0.35}, {0.6, -0.5, 0.35}, {-0.5, -0.4, 0.8}, {0.5, -0.4, 0.8}};
  scene.target = {0.0, 0.1, 0.1};
  scene.box = test::SceneBox{{-0.06, 0.05, 0.03}, {0.06, 0.17, 0.15}};
  const char* names[4] = {"left_bottom_view", "right_bottom_view", "left_top_view",
                          "right_top_view"};
  const std::uint8_t colours[4][3] = {{100, 150, 100}, {220, 40, 40}, {40, 80, 220}, {0, 0, 0}};
  std::mt19937 rng(1);
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "task" << YAML::Value << "hang_mug";
  y << YAML::Key << "feature_dim" << YAML::Value << feature_dim;
  y << YAML::Key << "reference_descriptors" << YAML::Value << "refs.npy";
  y << YAML::Key << "gripper_points" << YAML::Value << "gripper.npy";
  y << YAML::Key << "views" << YAML::Value << YAML::BeginSeq;
  std::vector<std::vector<std::uint8_t>> images;
  for (int v = 0; v < 4; ++v) {
    std::vector<std::uint8_t> rgb(scene.width * scene.height * 3);
    std::vector<std::uint16_t> depth = scene.depth(v);
    for (int py = 0; py < scene.height; ++py) {
      for (int px = 0; px < scene.width; ++px) {
        double t;
        const int l = scene.label_at(v, px, py, &t);
        for (int c = 0; c < 3; ++c) {
          const int shade = static_cast<int>(colours[l][c]) + static_cast<int>(rng() % 21) - 10;
          rgb[(py * scene.width + px) * 3 + c] =
              static_cast<std::uint8_t>(std::clamp(shade, 0, 255));
        }
      }
    }
    const std::string base = names[v];
    write_png((std::filesystem::path(dir) / (base + "_color.png")).string(),
              color_picture({rgb.data(), scene.height, scene.width}));
    cv::Mat d(scene.height, scene.width, CV_16UC1, depth.data());
    write_png((std::filesystem::path(dir) / (base + "_depth.png")).string(), d);
    images.push_back(std::move(rgb));
    const Matrix3Rows k = scene.intrinsic();
    const Matrix4Rows e = scene.world_in_camera(v);
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << base;
    y << YAML::Key << "color" << YAML::Value << base + "_color.png";
    y << YAML::Key << "depth" << YAML::Value << base + "_depth.png";
    y << YAML::Key << "intrinsic" << YAML::Value << YAML::BeginSeq;
    for (int i = 0; i < 3; ++i)
      y << YAML::Flow << std::vector<double>(k.begin() + 3 * i, k.begin() + 3 * i + 3);
    y << YAML::EndSeq << YAML::Key << "extrinsic" << YAML::Value << YAML::BeginSeq;
    for (int i = 0; i < 4; ++i)
      y << YAML::Flow << std::vector<double>(e.begin() + 4 * i, e.begin() + 4 * i + 4);
    y << YAML::EndSeq << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  std::ofstream((std::filesystem::path(dir) / "scene.yaml").string()) << y.c_str() << "\n";
  // Reference descriptors: click the projection of the box-top centre, a box-side centre
  // and a table point in each view (the authors click 4 reference photos; here the views).
  ColorPoolBackbone backbone(default_backbone_shape(scene.height, scene.width, feature_dim));
  const double targets[3][3] = {{0.0, 0.11, 0.15}, {0.0, 0.05, 0.09}, {-0.25, -0.15, 0.03}};
  std::vector<ColorImageView> views;
  for (const auto& im : images) views.push_back({im.data(), scene.height, scene.width});
  std::vector<std::vector<DescriptorClick>> clicks(3);
  for (int s = 0; s < 3; ++s) {
    for (int v = 0; v < 4; ++v) {
      const Matrix4Rows e = scene.world_in_camera(v);
      double c[3];
      for (int i = 0; i < 3; ++i) {
        c[i] = e[i * 4] * targets[s][0] + e[i * 4 + 1] * targets[s][1] +
               e[i * 4 + 2] * targets[s][2] + e[i * 4 + 3];
      }
      double t;
      const double u = scene.fx * c[0] / c[2] + scene.cx, vv = scene.fy * c[1] / c[2] + scene.cy;
      if (u < 0 || vv < 0 || u >= scene.width || vv >= scene.height) continue;
      if (scene.label_at(v, u, vv, &t) != s + (s == 2 ? -2 : 1)) continue;  // hidden there
      clicks[s].push_back({v, u, vv});
    }
  }
  save_reference_descriptors((std::filesystem::path(dir) / "refs.npy").string(),
                             compute_reference_descriptors(backbone, views, clicks));
  std::vector<float> gripper;
  for (int i = 0; i < 400; ++i) {  // a gripper-sized cluster above the box
    gripper.push_back(0.0f + 0.04f * (static_cast<float>(rng() % 1000) / 1000 - 0.5f));
    gripper.push_back(0.11f + 0.02f * (static_cast<float>(rng() % 1000) / 1000 - 0.5f));
    gripper.push_back(0.2f + 0.06f * static_cast<float>(rng() % 1000) / 1000);
  }
  const std::int64_t gshape[2] = {400, 3};
  write_npy_f32((std::filesystem::path(dir) / "gripper.npy").string(), gshape, gripper);
  return (std::filesystem::path(dir) / "scene.yaml").string();
}

}  // namespace gendp::tools
