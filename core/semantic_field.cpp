#include "core/semantic_field.h"

#include <algorithm>
#include <cmath>

#include "core/init_error.h"
#include "kernels/backproject.h"
#include "kernels/cosine_similarity.h"
#include "kernels/farthest_point_sampling.h"
#include "kernels/radius_exclusion.h"
#include "kernels/voxel_grid.h"

namespace gendp {
namespace {

constexpr int op(FieldStage s) {
  return static_cast<int>(s);
}

const SemanticFieldConfig& validated(const SemanticFieldConfig& c) {
  c.validate();
  return c;
}

bool finite_cloud(kernels::PointsView p) {
  for (std::int64_t i = 0; i < p.n; ++i) {
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.z[i])) return false;
  }
  return true;
}

// Float metres -> uint16 mm, round to nearest; no reading for NaN, inf, <= 0 and values that
// do not fit (>= 65.5355 m).
void metres_to_mm(const float* m, std::int64_t n, std::uint16_t* mm) {
  for (std::int64_t i = 0; i < n; ++i) {
    const float v = m[i] * 1000.0f;
    mm[i] = (v > 0.0f && v < 65535.5f) ? static_cast<std::uint16_t>(std::lround(v)) : 0;
  }
}

}  // namespace

const char* field_stage_name(FieldStage s) {
  switch (s) {
    case FieldStage::kBackproject:
      return "backproject";
    case FieldStage::kVoxel:
      return "voxel";
    case FieldStage::kRobotExclusion:
      return "robot_exclusion";
    case FieldStage::kCapacity:
      return "capacity";
    case FieldStage::kSurface:
      return "surface";
    case FieldStage::kFps:
      return "fps";
    case FieldStage::kField:
      return "field";
    case FieldStage::kSemantic:
      return "semantic";
    case FieldStage::kCount:
      break;
  }
  return "unknown";
}

ArenaPlan SemanticField::make_plan(const SemanticFieldConfig& c, Buffers* b) {
  ArenaPlan p;
  const std::size_t n = static_cast<std::size_t>(c.num_points);
  const std::size_t pix = static_cast<std::size_t>(c.image_width) * c.image_height;
  const std::size_t all = pix * static_cast<std::size_t>(c.num_views());
  const std::size_t cap = static_cast<std::size_t>(c.candidate_capacity);
  const bool sem = c.num_semantic > 0;
  const int dim = sem ? c.feature_dim : 0;
  b->output = p.persistent_array<float>("field.output", (3 + c.num_semantic) * n);
  b->features = p.persistent_array<float>("field.features", sem ? n * dim : 0);
  b->distance = p.persistent_array<float>("field.distance", n);
  b->valid = p.persistent_array<std::int32_t>("field.valid_views", n);
  b->refs = p.persistent_array<float>("field.reference_descriptors",
                                      sem ? static_cast<std::size_t>(c.num_semantic) * dim : 0);
  const int bp = op(FieldStage::kBackproject), vx = op(FieldStage::kVoxel);
  const int rb = op(FieldStage::kRobotExclusion), sf = op(FieldStage::kSurface);
  const int fp = op(FieldStage::kFps), fd = op(FieldStage::kField);
  b->depth_mm = p.scratch_array<std::uint16_t>("field.depth_mm", all, bp, fd);
  b->bp_x = p.scratch_array<float>("field.backproject_x", pix, bp, bp);
  b->bp_y = p.scratch_array<float>("field.backproject_y", pix, bp, bp);
  b->bp_z = p.scratch_array<float>("field.backproject_z", pix, bp, bp);
  b->bp_valid = p.scratch_array<std::uint8_t>("field.backproject_valid", pix, bp, bp);
  b->cloud_x = p.scratch_array<float>("field.cloud_x", all, bp, vx);
  b->cloud_y = p.scratch_array<float>("field.cloud_y", all, bp, vx);
  b->cloud_z = p.scratch_array<float>("field.cloud_z", all, bp, vx);
  b->voxel_scratch = p.scratch_array<std::uint32_t>(
      "field.voxel_scratch",
      static_cast<std::size_t>(
          kernels::voxel_downsample_scratch_u32(static_cast<std::int64_t>(all))),
      vx, vx);
  b->vox_x = p.scratch_array<float>("field.candidates_x", all, vx, fp);
  b->vox_y = p.scratch_array<float>("field.candidates_y", all, vx, fp);
  b->vox_z = p.scratch_array<float>("field.candidates_z", all, vx, fp);
  b->keep = p.scratch_array<std::uint8_t>("field.robot_keep", all, rb, rb);
  b->radius_scratch =
      p.scratch("field.robot_hash_grid",
                kernels::radius_exclusion_scratch_bytes(c.robot_cloud_capacity), rb, rb);
  b->cand_distance = p.scratch_array<float>("field.candidate_distance", cap, sf, sf);
  b->fusion_scratch = p.scratch_array<float>(
      "field.fusion_scratch", kernels::field_fusion_scratch_floats(c.num_views(), dim), sf, fd);
  b->fps_scratch = p.scratch("field.fps_scratch",
                             kernels::fps_scratch_bytes(static_cast<std::int64_t>(cap)), fp, fp);
  b->fps_index = p.scratch_array<std::int32_t>("field.fps_index",
                                               static_cast<std::size_t>(c.num_points), fp, fp);
  p.freeze();
  return p;
}

SemanticField::SemanticField(const SemanticFieldConfig& config,
                             std::span<const float> reference_descriptors)
    : config_(validated(config)), plan_(make_plan(config_, &h_)), arena_(plan_) {
  const auto f32 = [&](BufferHandle hd) { return arena_.view<float>(hd).data(); };
  output_ = f32(h_.output);
  features_ = f32(h_.features);
  distance_ = f32(h_.distance);
  valid_views_ = arena_.view<std::int32_t>(h_.valid).data();
  refs_ = f32(h_.refs);
  depth_mm_ = arena_.view<std::uint16_t>(h_.depth_mm).data();
  bp_x_ = f32(h_.bp_x);
  bp_y_ = f32(h_.bp_y);
  bp_z_ = f32(h_.bp_z);
  bp_valid_ = arena_.view<std::uint8_t>(h_.bp_valid).data();
  cloud_x_ = f32(h_.cloud_x);
  cloud_y_ = f32(h_.cloud_y);
  cloud_z_ = f32(h_.cloud_z);
  voxel_scratch_ = arena_.view<std::uint32_t>(h_.voxel_scratch).data();
  vox_x_ = f32(h_.vox_x);
  vox_y_ = f32(h_.vox_y);
  vox_z_ = f32(h_.vox_z);
  keep_ = arena_.view<std::uint8_t>(h_.keep).data();
  radius_scratch_ = arena_.data(h_.radius_scratch);
  cand_distance_ = f32(h_.cand_distance);
  fusion_scratch_ = f32(h_.fusion_scratch);
  fps_scratch_ = arena_.data(h_.fps_scratch);
  fps_index_ = arena_.view<std::int32_t>(h_.fps_index).data();
  out_size_ = static_cast<std::size_t>(config_.output_channels()) * n_total();
  feat_size_ = config_.num_semantic > 0 ? n_total() * config_.feature_dim : 0;

  const std::size_t want = static_cast<std::size_t>(config_.num_semantic) *
                           static_cast<std::size_t>(config_.feature_dim);
  if (config_.num_semantic > 0) {
    if (reference_descriptors.size() != want) {
      throw InitError("semantic field: reference descriptors hold " +
                      std::to_string(reference_descriptors.size()) +
                      " floats, expected S x D = " + std::to_string(config_.num_semantic) + " x " +
                      std::to_string(config_.feature_dim));
    }
    for (std::size_t i = 0; i < want; ++i) {
      if (!std::isfinite(reference_descriptors[i])) {
        throw InitError("semantic field: reference descriptor " +
                        std::to_string(i / config_.feature_dim) + " has a non-finite entry at " +
                        std::to_string(i % config_.feature_dim));
      }
    }
    std::copy(reference_descriptors.begin(), reference_descriptors.end(), refs_);
  }
  std::fill(output_, output_ + out_size_, 0.0f);
  std::fill(features_, features_ + feat_size_, 0.0f);
  std::fill(distance_, distance_ + n_total(), 1e3f);
  std::fill(valid_views_, valid_views_ + n_total(), 0);
  field_views_.resize(static_cast<std::size_t>(config_.num_views()));
}

void SemanticField::check_backbone(const FeatureBackbone& backbone) const {
  const BackboneShape s = backbone.shape();
  const std::string who = std::string("semantic field: backbone '") + backbone.name() + "' ";
  if (s.image_h != config_.image_height || s.image_w != config_.image_width) {
    throw InitError(who + "takes " + std::to_string(s.image_h) + "x" + std::to_string(s.image_w) +
                    " images, the field's views are " + std::to_string(config_.image_height) + "x" +
                    std::to_string(config_.image_width));
  }
  if (s.grid_h != config_.grid_h || s.grid_w != config_.grid_w || s.dim != config_.feature_dim) {
    throw InitError(who + "makes (" + std::to_string(s.grid_h) + ", " + std::to_string(s.grid_w) +
                    ", " + std::to_string(s.dim) + ") feature grids, the field expects (" +
                    std::to_string(config_.grid_h) + ", " + std::to_string(config_.grid_w) + ", " +
                    std::to_string(config_.feature_dim) + ")");
  }
}

StepStatus SemanticField::check_frame(const FieldFrame& f) const {
  if (static_cast<int>(f.views.size()) != config_.num_views()) {
    return {StepCode::kBadInput, "frame has a different number of views than the config"};
  }
  int present = 0;
  for (int v = 0; v < config_.num_views(); ++v) {
    const FieldViewFrame& view = f.views[v];
    const char* name = config_.views[v].c_str();  // stable for the builder's lifetime
    if (!view.present()) {
      if (config_.require_all_views) return {StepCode::kMissingView, name};
      continue;
    }
    ++present;
    if (!view.camera || view.camera->width != config_.image_width ||
        view.camera->height != config_.image_height) {
      return {StepCode::kBadInput, name};  // camera missing or of another image size
    }
    if (view.depth.mm &&
        (view.depth.width != config_.image_width || view.depth.height != config_.image_height)) {
      return {StepCode::kBadInput, name};  // depth image size
    }
    if (config_.num_semantic > 0 &&
        (!view.features.data || view.features.h != config_.grid_h ||
         view.features.w != config_.grid_w || view.features.dim != config_.feature_dim)) {
      return {StepCode::kBadInput, name};  // feature grid size
    }
  }
  if (present == 0) return {StepCode::kMissingView, "every view"};
  if (f.gripper_points.n != config_.num_gripper_points) {
    return {StepCode::kBadInput, "gripper points: count differs from num_gripper_points"};
  }
  if (f.robot_cloud.n < 0 || f.robot_cloud.n > config_.robot_cloud_capacity) {
    return {StepCode::kBadInput, "robot cloud: more points than robot_cloud_capacity"};
  }
  if (!finite_cloud(f.gripper_points)) return {StepCode::kNonFiniteInput, "gripper points"};
  if (!finite_cloud(f.robot_cloud)) return {StepCode::kNonFiniteInput, "robot cloud"};
  return StepStatus::success();
}

StepStatus SemanticField::step(const FieldFrame& frame) {
  const StepStatus bad = check_frame(frame);
  if (!bad.ok()) {
    ++stats_.failed_steps;
    return bad;
  }
  const SemanticFieldConfig& c = config_;
  const int nv = c.num_views();
  const std::int64_t pix = static_cast<std::int64_t>(c.image_width) * c.image_height;
  const bool sem = c.num_semantic > 0;
  const int dim = sem ? c.feature_dim : 0;

  // Back-projection and fusion.
  std::int64_t m = 0;
  int missing = 0;
  for (int v = 0; v < nv; ++v) {
    const FieldViewFrame& view = frame.views[v];
    kernels::FieldViewInput& fv = field_views_[v];
    if (!view.present()) {
      ++missing;
      fv = kernels::FieldViewInput{};
      continue;
    }
    const std::uint16_t* depth = view.depth.mm;
    if (!depth) {
      std::uint16_t* conv = depth_mm_ + v * pix;
      metres_to_mm(view.depth_metres, pix, conv);
      depth = conv;
    }
    kernels::BackprojectParams bp;
    bp.width = c.image_width;
    bp.height = c.image_height;
    bp.intrinsics = view.camera->intrinsics;
    bp.cam_to_world = view.camera->camera_to_world;
    bp.workspace = c.workspace;
    bp.depth_scale = c.depth_scale;
    kernels::backproject(bp, depth, bp_x_, bp_y_, bp_z_, bp_valid_);
    for (std::int64_t i = 0; i < pix; ++i) {
      cloud_x_[m] = bp_x_[i];
      cloud_y_[m] = bp_y_[i];
      cloud_z_[m] = bp_z_[i];
      m += bp_valid_[i];
    }
    fv.projection = kernels::ViewProjection{c.image_width, c.image_height, view.camera->intrinsics,
                                            view.camera->world_to_camera, c.depth_scale};
    fv.depth = depth;
    fv.features = kernels::FeatureGridView{view.features.data, view.features.h, view.features.w,
                                           view.features.dim};
  }
  stage(FieldStage::kBackproject);

  // Voxel downsample.
  const kernels::VoxelGridParams vg{c.voxel_size, c.workspace};
  const std::int64_t nvox =
      kernels::voxel_downsample(vg, kernels::PointsView{cloud_x_, cloud_y_, cloud_z_, m},
                                kernels::PointsSpan{vox_x_, vox_y_, vox_z_, m}, voxel_scratch_);
  stage(FieldStage::kVoxel);

  // Robot exclusion, compacted in place (the write index never passes the read index).
  kernels::radius_exclusion(kernels::PointsView{vox_x_, vox_y_, vox_z_, nvox}, frame.robot_cloud,
                            c.robot_exclusion_radius, keep_, radius_scratch_);
  std::int64_t nrob = 0;
  for (std::int64_t i = 0; i < nvox; ++i) {
    vox_x_[nrob] = vox_x_[i];
    vox_y_[nrob] = vox_y_[i];
    vox_z_[nrob] = vox_z_[i];
    nrob += keep_[i];
  }
  stage(FieldStage::kRobotExclusion);

  // Static capacity: an even stride over the voxel order, in place (src >= dst).
  std::int64_t ncand = nrob;
  if (nrob > c.candidate_capacity) {
    ncand = c.candidate_capacity;
    for (std::int64_t i = 0; i < ncand; ++i) {
      const std::int64_t src = i * nrob / ncand;
      vox_x_[i] = vox_x_[src];
      vox_y_[i] = vox_y_[src];
      vox_z_[i] = vox_z_[src];
    }
    ++stats_.frames_over_capacity;
    stats_.candidates_dropped += nrob - ncand;
  }
  stage(FieldStage::kCapacity);

  // Surface filter on the fused distance.
  kernels::field_fusion(
      field_views_.data(), nv, 0, c.mu, kernels::PointsView{vox_x_, vox_y_, vox_z_, ncand},
      kernels::FieldFusionOutput{cand_distance_, nullptr, nullptr}, fusion_scratch_);
  std::int64_t nsurf = 0;
  for (std::int64_t i = 0; i < ncand; ++i) {
    vox_x_[nsurf] = vox_x_[i];
    vox_y_[nsurf] = vox_y_[i];
    vox_z_[nsurf] = vox_z_[i];
    // A point with no valid view has distance 1e3, so this also requires one.
    nsurf += std::fabs(cand_distance_[i]) < c.surface_threshold ? 1 : 0;
  }
  stage(FieldStage::kSurface);
  if (nsurf == 0) {
    ++stats_.failed_steps;
    return {StepCode::kNoValidPoints, "no point passed the crop, robot and surface filters"};
  }

  // FPS to the object points; gripper points appended.
  const std::int64_t k = c.num_object_points();
  const std::int64_t n = c.num_points;
  kernels::fps(kernels::PointsView{vox_x_, vox_y_, vox_z_, nsurf}, k, fps_index_, fps_scratch_);
  float* ox = output_;
  float* oy = output_ + n;
  float* oz = output_ + 2 * n;
  for (std::int64_t i = 0; i < k; ++i) {
    const std::int32_t j = fps_index_[i];
    ox[i] = vox_x_[j];
    oy[i] = vox_y_[j];
    oz[i] = vox_z_[j];
  }
  for (std::int64_t i = 0; i < frame.gripper_points.n; ++i) {
    ox[k + i] = frame.gripper_points.x[i];
    oy[k + i] = frame.gripper_points.y[i];
    oz[k + i] = frame.gripper_points.z[i];
  }
  stage(FieldStage::kFps);

  // Field evaluation at every output point.
  kernels::field_fusion(
      field_views_.data(), nv, dim, c.mu, kernels::PointsView{ox, oy, oz, n},
      kernels::FieldFusionOutput{distance_, valid_views_, sem ? features_ : nullptr},
      fusion_scratch_);
  stage(FieldStage::kField);

  if (sem) {
    kernels::cosine_similarity_clamped(features_, n, dim, refs_, c.num_semantic, output_ + 3 * n,
                                       n);
  }
  stage(FieldStage::kSemantic);

  stats_.backprojected = m;
  stats_.voxels = nvox;
  stats_.after_robot = nrob;
  stats_.candidates = ncand;
  stats_.surface = nsurf;
  stats_.short_frames += nsurf < k ? 1 : 0;
  stats_.missing_views += missing;
  ++stats_.steps;
  return StepStatus::success();
}

}  // namespace gendp
