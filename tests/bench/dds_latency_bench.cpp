// Camera-publish -> chunk-received latency over Cyclone DDS on loopback, with the policy
// step inside: a camera side publishes one instant (4 views x 240 x 320 colour + uint16
// depth, the twin's sizes, and the joint states); the policy node (platform/dds/policy_node.h,
// what `gendp deploy` runs) takes them, builds the field and runs the static policy step on
// every instant (replan_every 1: the worst case); an arm-side reader takes the chunk.
// Reported per instant: the whole latency (p50 / p99 counters), the node's field + policy
// time, and the share left to DDS (serialisation, loopback transport, wake-ups, the node's
// copies out of the samples). Policy: the `cpu` preset reading an xyz-only field of 1000
// points (the "w/o semantics" input; no backbone, so the number is DDS + field + policy),
// random weights. All three participants live in this process, on one domain.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "core/robot_model.h"
#include "platform/dds/policy_node.h"
#include "platform/thread_pool.h"
#include "tests/dds/scene_camera_side.h"
#include "tests/support/field_bench_scene.h"
#include "tests/support/panda_robot_set.h"
#include "tests/support/policy_test_data.h"
#include "tests/support/robot_test_assets.h"

namespace gendp::dds {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

void BM_CameraToChunkLatency(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  constexpr std::uint32_t kDomain = 131;
  DdsDomain domain(kDomain, loopback_config_xml());
  DdsParticipant cameras_side(kDomain), policy_side(kDomain), arm_side(kDomain);

  const ::gendp::test::FieldScene scene = ::gendp::test::bench_scene();
  RobotSet robots = ::gendp::test::panda_robot_set(Eigen::Vector3d(0.45, 0.05, 0.03));
  ObservationPipelineConfig pc;
  pc.field = ::gendp::test::bench_config(scene, 1000, 100, 1, 384);
  pc.field.num_semantic = 0;  // xyz only: no backbone
  pc.gripper.num_points = 100;
  ObservationPipeline pipeline(pc, robots, nullptr, {});

  PolicyConfig cfg = PolicyConfig::cpu();
  cfg.encoder.in_channels = 3;
  cfg.threads = threads;
  const std::string weights =
      (std::filesystem::temp_directory_path() / "gendp_dds_latency_bench.safetensors").string();
  ::gendp::test::write_random_policy(cfg, weights, 3);
  const auto model = PolicyModel::load(weights, cfg);
  std::filesystem::remove(weights);
  PolicyData data(*model);
  ThreadPool pool(threads);

  PolicyNodeConfig nc;
  nc.views = pc.field.views;
  nc.height = scene.height;
  nc.width = scene.width;
  nc.joint_dof = 8;  // 7 arm joints + the driven finger
  nc.replan_every = 1;
  PolicyNode node(policy_side, nc, pipeline, *model, data, pool);
  DdsReader<ActionChunkMsg> chunks(arm_side, kActionChunkTopic, action_qos());

  test::SceneCameraSide cameras(cameras_side, nc.views, scene);
  if (!cameras.wait_for_node(5.0)) {
    state.SkipWithError("DDS endpoints did not match on loopback");
    return;
  }
  const double ready_end = now_s() + 5.0;
  while (!node.cameras_ready() && now_s() < ready_end) {
    node.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!node.cameras_ready()) {
    state.SkipWithError("camera info never arrived");
    return;
  }

  std::vector<double> q(::gendp::test::kPandaReady.begin(), ::gendp::test::kPandaReady.end());
  std::vector<double> total_ms, compute_ms;
  int lost = 0;
  std::int64_t k = 0;
  for (auto _ : state) {
    const double stamp = 0.1 * static_cast<double>(++k);
    const double t0 = now_s();
    for (std::size_t v = 0; v < nc.views.size(); ++v) {
      cameras.write_color(v, stamp);
      cameras.write_depth(v, stamp);
    }
    cameras.write_joints(stamp, q);
    // The node's loop (as `gendp deploy` runs it, polling), then the arm side's.
    bool got = false, published = false;
    double compute = 0;
    const double give_up = t0 + 2.0;
    while (!got && now_s() < give_up) {
      if (!published) {
        node.poll();
        if (node.step(now_s()) == NodeStep::kPublished) {
          published = true;
          compute = node.last_field_ms() + node.last_policy_ms();
        }
      }
      chunks.take([&](const ActionChunkMsg&, const dds_sample_info_t&) { got = true; });
    }
    const double t1 = now_s();
    if (!got) {
      ++lost;
      continue;
    }
    total_ms.push_back(1e3 * (t1 - t0));
    compute_ms.push_back(compute);
  }
  if (total_ms.empty()) {
    state.SkipWithError("no chunk arrived");
    return;
  }
  std::vector<double> dds_ms(total_ms.size());
  for (std::size_t i = 0; i < total_ms.size(); ++i) dds_ms[i] = total_ms[i] - compute_ms[i];
  state.counters["latency_p50_ms"] = percentile(total_ms, 0.5);
  state.counters["latency_p99_ms"] = percentile(total_ms, 0.99);
  state.counters["field_policy_p50_ms"] = percentile(compute_ms, 0.5);
  state.counters["dds_p50_ms"] = percentile(dds_ms, 0.5);
  state.counters["dds_p99_ms"] = percentile(dds_ms, 0.99);
  state.counters["dds_share_p50"] = percentile(dds_ms, 0.5) / percentile(total_ms, 0.5);
  state.counters["instants"] = static_cast<double>(total_ms.size());
  state.counters["lost"] = lost;
}
BENCHMARK(BM_CameraToChunkLatency)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(300)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace gendp::dds

BENCHMARK_MAIN();
