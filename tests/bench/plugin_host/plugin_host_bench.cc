// What running a plugin in a worker process costs per call, against in process:
// a small motion call (the socket round trip) and a 640x480 plan whose frame lies
// in the shared arena (offsets only) or elsewhere (copied into the arena).
// Run: build/bench/plugin_host_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "plugin_host/isolated_plugins.h"
#include "plugin_host/plugin_host.h"

namespace {

using namespace checkout::host;

const std::string kFakes = CHECKOUT_FAKE_PLUGIN_DIR;
const std::string kWorker = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-plugin-worker";
constexpr uint32_t kW = 640, kH = 480;

IsolationOptions options(std::shared_ptr<SharedArena> arena) {
  IsolationOptions o;
  o.worker = kWorker;
  o.arena = std::move(arena);
  return o;
}

// A 640x480 frame with no depth but one point (the fake planner scans it all).
void fill_frame(float* xyz) {
  for (size_t i = 0; i < size_t{kW} * kH * 3; ++i) xyz[i] = std::nanf("");
  float* last = xyz + (size_t{kW} * kH - 1) * 3;
  last[0] = 0.1f, last[1] = 0.1f, last[2] = 0.9f;
}

checkout_depth_frame frame_at(const float* xyz) {
  checkout_depth_frame f{};
  f.width = kW;
  f.height = kH;
  f.xyz = xyz;
  f.camera_pose.orientation[0] = 1;
  return f;
}

void BM_ExecuteGrasp_InProcess(benchmark::State& state) {
  PluginHost host({kFakes});
  RobotDriver d(host.load("fake_robot", CHECKOUT_KIND_ROBOT_DRIVER), "{}");
  for (auto _ : state) benchmark::DoNotOptimize(d.execute_grasp(checkout_grasp{}));
}
BENCHMARK(BM_ExecuteGrasp_InProcess);

void BM_ExecuteGrasp_Isolated(benchmark::State& state) {
  IsolatedRobotDriver d(kFakes + "/libfake_robot.so", "{}", options(nullptr));
  for (auto _ : state) benchmark::DoNotOptimize(d.execute_grasp(checkout_grasp{}));
}
BENCHMARK(BM_ExecuteGrasp_Isolated);

void BM_Plan640x480_InProcess(benchmark::State& state) {
  PluginHost host({kFakes});
  GraspPlanner p(host.load("fake_planner", CHECKOUT_KIND_GRASP_PLANNER), "{}");
  std::vector<float> xyz(size_t{kW} * kH * 3);
  fill_frame(xyz.data());
  for (auto _ : state) benchmark::DoNotOptimize(p.plan(frame_at(xyz.data()), 8));
}
BENCHMARK(BM_Plan640x480_InProcess)->Unit(benchmark::kMicrosecond);

void BM_Plan640x480_IsolatedFrameInArena(benchmark::State& state) {
  auto arena = std::make_shared<SharedArena>();
  IsolatedGraspPlanner p(kFakes + "/libfake_planner.so", "{}", options(arena));
  // Where an isolated driver's worker would have written it.
  auto* xyz =
      reinterpret_cast<float*>(arena->base() + arena->region(SharedArena::kDriverFrame).offset);
  fill_frame(xyz);
  for (auto _ : state) benchmark::DoNotOptimize(p.plan(frame_at(xyz), 8));
}
BENCHMARK(BM_Plan640x480_IsolatedFrameInArena)->Unit(benchmark::kMicrosecond);

void BM_Plan640x480_IsolatedFrameCopied(benchmark::State& state) {
  IsolatedGraspPlanner p(kFakes + "/libfake_planner.so", "{}", options(nullptr));
  std::vector<float> xyz(size_t{kW} * kH * 3);
  fill_frame(xyz.data());
  for (auto _ : state) benchmark::DoNotOptimize(p.plan(frame_at(xyz.data()), 8));
}
BENCHMARK(BM_Plan640x480_IsolatedFrameCopied)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
