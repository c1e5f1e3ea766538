#pragma once
// Demonstration episodes (spec §6 HDF5 files) -> what the policy trains on: per frame the
// (3 + S) x N semantic field made by the same ObservationPipeline the robot runs, and the
// 10-D-per-arm action (Euler `cartesian_action` converted to xyz + 6-D rotation + gripper).
//
// Fields are computed once per episode and cached in `cache_dir` as
// `<episode stem>-<key>.safetensors` (tensors "fields" (T, C, N) and "actions" (T, A)), key =
// 64-bit FNV-1a of the episode file's bytes, the field config, the backbone, the reference
// descriptors and the robot description: changing any of them makes a new entry. Entries
// are written under a temporary name and renamed, so a crash never leaves a half-written
// entry that a later run would trust.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/feature_backbone.h"
#include "core/observation_pipeline.h"
#include "platform/episode_file.h"
#include "train/policy_trainer.h"

namespace gendp::train {

struct DatasetSpec {
  ObservationPipelineConfig pipeline;
  std::string urdf_path = "assets/robots/panda/panda.urdf";
  // Makes the backbone (null when pipeline.field.num_semantic == 0).
  std::function<std::unique_ptr<FeatureBackbone>()> make_backbone;
  std::string backbone_key;  // what identifies the backbone and its settings in the cache key
  std::vector<float> reference_descriptors;  // S x D
  std::string cache_dir;                     // "" = no cache
};

struct DatasetReport {
  int loaded = 0, skipped = 0, cache_hits = 0;
  std::vector<std::string> skipped_messages;   // one per skipped episode: the error
  double precompute_seconds = 0;               // fields computed (cache misses) only
  std::int64_t frames = 0, failed_frames = 0;  // failed_frames: field step errors
};

using ::gendp::list_episode_files;  // platform/episode_file.h

// Euler cartesian_action (T, 7 arms) -> (T, 10 arms) float32: xyz, rot6d, gripper per arm.
std::vector<float> cartesian_to_action10(const Episode& e);

// Loads every file; with skip_bad an episode that fails (corrupt, missing key, missing view,
// mismatched lengths, a frame whose field fails) is skipped with its message recorded;
// without it the first failure throws (InitError naming the file and key).
std::vector<EpisodeTensors> load_episode_tensors(
    const std::vector<std::string>& files, const DatasetSpec& spec, bool skip_bad,
    DatasetReport* report, const std::function<void(int done, int total)>& progress = nullptr);

}  // namespace gendp::train
