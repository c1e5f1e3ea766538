#pragma once
// The 3D semantic field builder (spec §1): V calibrated RGB-D views + per-view feature grids
// + the robot's dense cloud and gripper points -> the (3 + S) x N point cloud the policy
// reads, world frame, xyz rows first, then S semantic channels.
//
// Statically sized: the constructor validates the config and the reference descriptors
// (InitError naming the field), plans every buffer in one arena (persistent: output,
// fused features, descriptors; scratch overlaid by lifetime) and allocates it. step()
// allocates nothing and never throws; it returns a StepStatus.
//
// Stages of one step (FieldStage, in order):
//   back-project   each present view's depth (uint16 mm, or float metres converted to mm:
//                  NaN/inf/<= 0/>= 65.535 m become 0 = no reading) with the workspace crop
//                  (kernels/backproject.h), fused into one cloud in view order;
//   voxel          2 mm voxel downsample (kernels/voxel_grid.h), ordered by voxel key;
//   robot          drop points closer than robot_exclusion_radius to the robot cloud
//                  (kernels/radius_exclusion.h);
//   capacity       more than candidate_capacity survivors: keep indices floor(i M / C),
//                  i < C (an even stride over the voxel order) and count it in the stats;
//   surface        fused distance at every candidate (kernels/field_fusion.h, distance
//                  only); keep those with a valid view and |distance| < surface_threshold;
//   fps            farthest point sampling to N - N_gripper, start at the first candidate
//                  (kernels/farthest_point_sampling.h); fewer candidates than that: FPS
//                  repeats index 0 after every candidate is taken (counted as a short frame);
//   field          field evaluation at the object points and the gripper points appended
//                  after them (features + distance + valid-view count);
//   semantic       S channels = clamp(cos_sim(f, r_s), 0, 1), NaN -> 0.
// With S = 0 ("w/o semantics") no feature grid is read and the field/semantic stages only
// compute distances.
//
// Documented input handling:
//   missing view  (no depth given): left out of back-projection and invalid for every point
//                 in the field evaluation, so the denominator counts the remaining views;
//                 counted in stats; returns kMissingView (writing nothing) only when
//                 config.require_all_views. All views missing -> kMissingView.
//   zero depth    no reading: no point from that pixel, and a point projecting there is
//                 invalid for that view.
//   wrong sizes   (depth, camera, feature grid, gripper point count, robot cloud over its
//                 capacity) -> kBadInput naming the view or input; nothing is written.
//   non-finite    gripper points or robot cloud -> kNonFiniteInput.
//   nothing left  after the surface filter -> kNoValidPoints; the output keeps the last
//                 frame's values.
// Colour images are not read (the backbone consumes them); they travel with the view so one
// frame struct carries everything.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/arena.h"
#include "core/arena_plan.h"
#include "core/camera_model.h"
#include "core/feature_backbone.h"
#include "core/image_view.h"
#include "core/semantic_field_config.h"
#include "core/step_status.h"
#include "kernels/field_fusion.h"
#include "kernels/geometry.h"

namespace gendp {

enum class FieldStage : int {
  kBackproject = 0,
  kVoxel,
  kRobotExclusion,
  kCapacity,
  kSurface,
  kFps,
  kField,
  kSemantic,
  kCount
};
const char* field_stage_name(FieldStage s);
inline constexpr int kFieldStageCount = static_cast<int>(FieldStage::kCount);

// Called after each stage of a step (benchmarks time the stages with it). Must not
// allocate or throw.
class FieldStageObserver {
 public:
  virtual ~FieldStageObserver() = default;
  virtual void stage_done(FieldStage stage) = 0;
};

struct FieldViewFrame {
  ColorImageView color;                 // not read by the builder
  DepthImageView depth;                 // uint16 mm
  const float* depth_metres = nullptr;  // alternative to depth.mm: H x W float metres
  const CameraModel* camera = nullptr;  // this frame's calibration (validated when made)
  FeatureGridView features;             // grid_h x grid_w x D; read only when S > 0
  bool present() const { return depth.mm != nullptr || depth_metres != nullptr; }
};

struct FieldFrame {
  std::span<const FieldViewFrame> views;  // config.views order
  kernels::PointsView robot_cloud;        // world frame, at most robot_cloud_capacity points
  kernels::PointsView gripper_points;     // world frame, exactly num_gripper_points
};

struct SemanticFieldStats {
  // Point counts of the last successful step, stage by stage.
  std::int64_t backprojected = 0;  // in the workspace, all views
  std::int64_t voxels = 0;
  std::int64_t after_robot = 0;
  std::int64_t candidates = 0;  // after the capacity limit
  std::int64_t surface = 0;     // kept by the surface filter (FPS input)
  // Totals over all steps.
  std::int64_t steps = 0;                 // steps that produced an output
  std::int64_t failed_steps = 0;          // steps that returned a non-ok status
  std::int64_t frames_over_capacity = 0;  // steps whose candidates exceeded the capacity
  std::int64_t candidates_dropped = 0;    // candidates removed by the capacity limit
  std::int64_t short_frames = 0;          // steps with fewer surface points than N - N_gripper
  std::int64_t missing_views = 0;         // view-steps with no depth
};

class SemanticField {
 public:
  // reference_descriptors: S x D floats, row per descriptor (ignored when S = 0).
  SemanticField(const SemanticFieldConfig& config, std::span<const float> reference_descriptors);

  SemanticField(const SemanticField&) = delete;
  SemanticField& operator=(const SemanticField&) = delete;

  StepStatus step(const FieldFrame& frame);

  // (3 + S) x N, row-major: x row, y row, z row, then one row per semantic channel.
  std::span<const float> output() const { return {output_, out_size_}; }
  // N x D fused features (empty when S = 0), N fused distances, N valid-view counts.
  std::span<const float> features() const { return {features_, feat_size_}; }
  std::span<const float> distances() const { return {distance_, n_total()}; }
  std::span<const std::int32_t> valid_views() const { return {valid_views_, n_total()}; }

  const SemanticFieldConfig& config() const { return config_; }
  const SemanticFieldStats& stats() const { return stats_; }
  const ArenaPlan& plan() const { return arena_.plan(); }
  std::size_t arena_bytes() const { return arena_.used_bytes(); }

  // Throws InitError if the backbone's image size, grid or D differ from the config.
  void check_backbone(const FeatureBackbone& backbone) const;
  void set_stage_observer(FieldStageObserver* observer) { observer_ = observer; }

 private:
  struct Buffers;
  static ArenaPlan make_plan(const SemanticFieldConfig& c, Buffers* b);
  std::size_t n_total() const { return static_cast<std::size_t>(config_.num_points); }
  StepStatus check_frame(const FieldFrame& frame) const;
  void stage(FieldStage s) {
    if (observer_) observer_->stage_done(s);
  }

  SemanticFieldConfig config_;
  struct Buffers {
    BufferHandle output, features, distance, valid, refs;
    BufferHandle depth_mm, bp_x, bp_y, bp_z, bp_valid;
    BufferHandle cloud_x, cloud_y, cloud_z, voxel_scratch, vox_x, vox_y, vox_z;
    BufferHandle keep, radius_scratch, cand_distance, fusion_scratch, fps_scratch, fps_index;
  } h_;
  ArenaPlan plan_;
  Arena arena_;
  // Typed pointers into the arena, resolved at init.
  float* output_ = nullptr;
  float* features_ = nullptr;
  float* distance_ = nullptr;
  std::int32_t* valid_views_ = nullptr;
  float* refs_ = nullptr;
  std::uint16_t* depth_mm_ = nullptr;
  float *bp_x_ = nullptr, *bp_y_ = nullptr, *bp_z_ = nullptr;
  std::uint8_t* bp_valid_ = nullptr;
  float *cloud_x_ = nullptr, *cloud_y_ = nullptr, *cloud_z_ = nullptr;
  std::uint32_t* voxel_scratch_ = nullptr;
  float *vox_x_ = nullptr, *vox_y_ = nullptr, *vox_z_ = nullptr;
  std::uint8_t* keep_ = nullptr;
  void* radius_scratch_ = nullptr;
  float* cand_distance_ = nullptr;
  float* fusion_scratch_ = nullptr;
  void* fps_scratch_ = nullptr;
  std::int32_t* fps_index_ = nullptr;
  std::size_t out_size_ = 0, feat_size_ = 0;
  std::vector<kernels::FieldViewInput> field_views_;  // sized at init, rewritten per step
  SemanticFieldStats stats_;
  FieldStageObserver* observer_ = nullptr;
};

}  // namespace gendp
