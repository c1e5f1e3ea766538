// Instructions of one semantic field step (hang-mug config: 4 views x 240 x 320, N 4000 /
// 400, S 3, D 1024) over 20 different frames: the box moves around the table and the depth
// noise changes, so candidate counts, the surface set and FPS work differ per frame. The
// spread is report only (limit -1): the work legitimately depends on how many points the
// views see; the static candidate capacity is what bounds the worst case.
#include <cstdio>
#include <vector>

#include "core/semantic_field.h"
#include "tests/support/field_bench_scene.h"
#include "tests/timing/timing_frames.h"

int main() {
  using namespace gendp;
  timing::declare_spread_limit(-1);
  const int dim = 1024, frames = 20;
  const test::FieldScene base = test::bench_scene();
  const SemanticFieldConfig config = test::bench_config(base, 4000, 400, 3, dim);
  const auto labels = test::random_labels(dim, 3);
  std::vector<float> refs;
  for (int s = 0; s < 3; ++s) refs.insert(refs.end(), labels[s].begin(), labels[s].end());
  SemanticField field(config, refs);
  std::vector<test::SceneFrame> scenes;
  scenes.reserve(frames);
  for (int f = 0; f < frames; ++f) {
    const test::FieldScene s = test::bench_scene(-0.2 + 0.02 * f, -0.1 + 0.015 * (f % 7));
    scenes.emplace_back(s, 24, 32, dim, labels);
    test::make_bench_frame(s, config, 10 + f, &scenes.back());
  }
  std::printf("%s\n", field.plan().report().c_str());
  for (int f = 0; f < frames; ++f) {
    const FieldFrame ff = scenes[f].frame();
    char label[32];
    std::snprintf(label, sizeof label, "frame %d", f);
    StepStatus st;
    timing::measure_frame(label, [&] { st = field.step(ff); });
    const SemanticFieldStats& s = field.stats();
    std::printf("%s: %s, backprojected %lld, voxels %lld, candidates %lld, surface %lld\n", label,
                step_code_name(st.code), static_cast<long long>(s.backprojected),
                static_cast<long long>(s.voxels), static_cast<long long>(s.candidates),
                static_cast<long long>(s.surface));
    if (!st.ok()) return 1;
  }
  std::printf("frames over capacity: %lld\n",
              static_cast<long long>(field.stats().frames_over_capacity));
  return 0;
}
