#include "train/episode_dataset.h"

#include "platform/episode_observation.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/init_error.h"
#include "core/rotation_repr.h"
#include "core/safetensors.h"
#include "platform/field_config_yaml.h"
#include "train/torch_view.h"

namespace gendp::train {

namespace fs = std::filesystem;

std::vector<float> cartesian_to_action10(const Episode& e) {
  const int arms = e.arms;
  std::vector<float> out(static_cast<std::size_t>(e.frames * 10 * arms));
  for (std::int64_t t = 0; t < e.frames; ++t) {
    for (int a = 0; a < arms; ++a) {
      const double* c = &e.cartesian_action[(t * arms + a) * 7];
      float* o = &out[(t * arms + a) * 10];
      const Rot6d r6 = euler_xyz_to_rot6d(Eigen::Vector3d(c[3], c[4], c[5]));
      o[0] = static_cast<float>(c[0]);
      o[1] = static_cast<float>(c[1]);
      o[2] = static_cast<float>(c[2]);
      for (int k = 0; k < 6; ++k) o[3 + k] = static_cast<float>(r6[k]);
      o[9] = static_cast<float>(c[6]);
    }
  }
  return out;
}

namespace {

std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

std::uint64_t hash_file(std::uint64_t h, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InitError("'" + path + "': cannot open");
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = fnv1a(h, buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  return h;
}

std::string cache_key(const std::string& file, const DatasetSpec& spec) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  const std::string fmt = "gendp-field-cache-v1;";
  h = fnv1a(h, fmt.data(), fmt.size());
  h = hash_file(h, file);
  const std::string cfg = describe_field_config(spec.pipeline) + "|" + spec.backbone_key;
  h = fnv1a(h, cfg.data(), cfg.size());
  h = fnv1a(h, spec.reference_descriptors.data(), spec.reference_descriptors.size() * 4);
  h = hash_file(h, spec.urdf_path);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// Computes the fields of every frame. InitError naming the file (and key/frame) on failure.
EpisodeTensors compute_episode(const std::string& file, const Episode& ep, const DatasetSpec& spec,
                               const std::shared_ptr<const RobotModel>& model,
                               FeatureBackbone* backbone, DatasetReport* report) {
  const SemanticFieldConfig& fc = spec.pipeline.field;
  EpisodeObservation obs(ep, fc, model, file);
  ObservationPipeline pipe(spec.pipeline, obs.robots(), backbone, spec.reference_descriptors);
  const int C = fc.output_channels(), N = fc.num_points;
  EpisodeTensors out;
  out.name = fs::path(file).filename().string();
  out.fields = torch::empty({ep.frames, C, N});
  for (std::int64_t t = 0; t < ep.frames; ++t) {
    obs.load_frame(t);
    const StepStatus s = pipe.step(obs.views(), obs.joint_positions());
    if (!s.ok()) {
      if (report) ++report->failed_frames;
      throw InitError("episode '" + file + "': frame " + std::to_string(t) +
                      ": field step failed: " + step_code_name(s.code) + " (" + s.detail + ")");
    }
    const auto o = pipe.output();
    std::copy(o.begin(), o.end(), out.fields[t].data_ptr<float>());
  }
  auto act = cartesian_to_action10(ep);
  out.actions = tensor_view(act.data(), {ep.frames, 10 * ep.arms}).clone();
  return out;
}

void write_cache(const std::string& path, const EpisodeTensors& e, const std::string& source) {
  const auto f = e.fields.contiguous(), a = e.actions.contiguous();
  std::vector<TensorToWrite> ts(2);
  ts[0] = {"actions",
           Dtype::kF32,
           {a.size(0), a.size(1)},
           {reinterpret_cast<const std::byte*>(a.data_ptr<float>()),
            static_cast<std::size_t>(a.numel()) * 4}};
  ts[1] = {"fields",
           Dtype::kF32,
           {f.size(0), f.size(1), f.size(2)},
           {reinterpret_cast<const std::byte*>(f.data_ptr<float>()),
            static_cast<std::size_t>(f.numel()) * 4}};
  write_safetensors(path, ts, {{"gendp.cache.source", source}});  // tmp + rename inside
}

bool read_cache(const std::string& path, const DatasetSpec& spec, EpisodeTensors* out) {
  if (!fs::exists(path)) return false;
  const auto file = SafetensorsFile::read(path);
  const TensorInfo* f = file.find("fields");
  const TensorInfo* a = file.find("actions");
  const SemanticFieldConfig& fc = spec.pipeline.field;
  if (!f || !a || f->shape.size() != 3 || a->shape.size() != 2 ||
      f->shape[1] != fc.output_channels() || f->shape[2] != fc.num_points ||
      a->shape[0] != f->shape[0]) {
    throw InitError("field cache '" + path + "': unexpected tensors; delete the file to rebuild");
  }
  out->fields = torch::empty({f->shape[0], f->shape[1], f->shape[2]});
  out->actions = torch::empty({a->shape[0], a->shape[1]});
  file.to_f32(*f, {out->fields.data_ptr<float>(), static_cast<std::size_t>(out->fields.numel())});
  file.to_f32(*a, {out->actions.data_ptr<float>(), static_cast<std::size_t>(out->actions.numel())});
  return true;
}

}  // namespace

std::vector<EpisodeTensors> load_episode_tensors(const std::vector<std::string>& files,
                                                 const DatasetSpec& spec, bool skip_bad,
                                                 DatasetReport* report,
                                                 const std::function<void(int, int)>& progress) {
  DatasetReport local;
  DatasetReport& r = report ? *report : local;
  std::shared_ptr<const RobotModel> model;
  std::unique_ptr<FeatureBackbone> backbone;
  std::vector<EpisodeTensors> out;
  if (!spec.cache_dir.empty()) fs::create_directories(spec.cache_dir);
  int done = 0;
  for (const std::string& file : files) {
    try {
      const std::string key = cache_key(file, spec);
      const std::string cache =
          spec.cache_dir.empty() ? ""
                                 : (fs::path(spec.cache_dir) /
                                    (fs::path(file).stem().string() + "-" + key + ".safetensors"))
                                       .string();
      EpisodeTensors e;
      e.name = fs::path(file).filename().string();
      if (!cache.empty() && read_cache(cache, spec, &e)) {
        ++r.cache_hits;
      } else {
        const auto t0 = std::chrono::steady_clock::now();
        const Episode ep = read_episode(file, spec.pipeline.field.views);
        if (!model) {
          model = std::make_shared<const RobotModel>(RobotModel::from_urdf_file(spec.urdf_path));
        }
        if (!backbone && spec.pipeline.field.num_semantic > 0) {
          if (!spec.make_backbone) throw InitError("dataset: semantic channels need a backbone");
          backbone = spec.make_backbone();
        }
        e = compute_episode(file, ep, spec, model, backbone.get(), &r);
        r.precompute_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!cache.empty()) write_cache(cache, e, file);
      }
      r.frames += e.fields.size(0);
      ++r.loaded;
      out.push_back(std::move(e));
    } catch (const std::exception& ex) {
      if (!skip_bad) throw;
      ++r.skipped;
      r.skipped_messages.push_back(ex.what());
    }
    if (progress) progress(++done, static_cast<int>(files.size()));
  }
  return out;
}

}  // namespace gendp::train
