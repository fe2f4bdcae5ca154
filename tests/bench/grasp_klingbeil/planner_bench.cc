// The whole planner on a 640x480 DEV scene, 1 and 2 threads, with each stage's
// time as a counter (ms per frame); and on a rendered frame whose camera pose is
// known, in the camera view, the top-down view and both. Run from the repo root:
//   build/bench/grasp_klingbeil_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cstdio>
#include <filesystem>
#include <optional>

#include <benchmark/benchmark.h>

#include "frame_io.h"
#include "planner.h"
#include "synthetic_frames.h"

namespace gk = checkout::grasp_klingbeil;

namespace {

const gk::LoadedFrame* scene() {
  static std::optional<gk::LoadedFrame> frame = [] () -> std::optional<gk::LoadedFrame> {
    const char* path = "../shared/data/scenes/mosd_learn36.pcd";
    if (!std::filesystem::exists(path)) return std::nullopt;
    return gk::load_frame(path, std::nullopt);
  }();
  return frame ? &*frame : nullptr;
}

void BM_Plan(benchmark::State& state, int downsample) {
  const gk::LoadedFrame* frame = scene();
  if (!frame) {
    state.SkipWithError("no ../shared/data/scenes/mosd_learn36.pcd (run from the repo root)");
    return;
  }
  gk::PlannerConfig config;
  config.threads = static_cast<int>(state.range(0));
  config.downsample = downsample;
  gk::Planner planner(config);
  gk::StageTimes sum;
  double lent = 0;
  for (auto _ : state) {
    auto grasps = planner.plan(frame->view());
    benchmark::DoNotOptimize(grasps);
    lent += planner.last_report().lent_jobs;
    const gk::StageTimes& t = planner.last_report().times;
    sum.plane_ms += t.plane_ms;
    sum.render_ms += t.render_ms;
    sum.prepare_ms += t.prepare_ms + t.densify_ms;
    sum.normals_ms += t.normals_ms;
    sum.planar_ms += t.planar_ms;
    sum.robust_ms += t.robust_ms;
    sum.collision_ms += t.collision_ms;
    sum.camera_view_ms += t.camera_view_ms;
    sum.top_down_view_ms += t.top_down_view_ms;
    sum.cpu_ms += t.cpu_ms;
  }
  // No pose on a DEV frame: the table is found in it, then both views (issue 12).
  const double n = static_cast<double>(state.iterations());
  state.counters["plane_ms"] = sum.plane_ms / n;
  state.counters["render_ms"] = sum.render_ms / n;
  state.counters["camera_view_ms"] = sum.camera_view_ms / n;
  state.counters["top_down_view_ms"] = sum.top_down_view_ms / n;
  state.counters["prepare_densify_ms"] = sum.prepare_ms / n;
  state.counters["normals_ms"] = sum.normals_ms / n;
  state.counters["planar_ms"] = sum.planar_ms / n;
  state.counters["robust_ms"] = sum.robust_ms / n;
  state.counters["collision_ms"] = sum.collision_ms / n;
  state.counters["process_cpu_ms"] = sum.cpu_ms / n;
  state.counters["lent_jobs"] = lent / n;
}

// A 7 x 5 x 10 cm box from a head camera 43 deg off straight down (robot_sim's).
void BM_PlanWithPose(benchmark::State& state, const char* approach_view) {
  static const gk::testing::SyntheticFrame f =
      gk::testing::render(0.9, 43.0, gk::testing::SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
  gk::PlannerConfig config;
  config.approach_view = approach_view;
  config.threads = static_cast<int>(state.range(0));
  gk::Planner planner(config);
  gk::DepthFrameView view = f.view();
  view.camera_pose = f.world_from_camera;
  gk::StageTimes sum;
  double lent = 0;
  for (auto _ : state) {
    auto grasps = planner.plan(view);
    benchmark::DoNotOptimize(grasps);
    lent += planner.last_report().lent_jobs;
    const gk::StageTimes& t = planner.last_report().times;
    sum.plane_ms += t.plane_ms;
    sum.render_ms += t.render_ms;
    sum.prepare_ms += t.prepare_ms + t.densify_ms;
    sum.normals_ms += t.normals_ms;
    sum.planar_ms += t.planar_ms;
    sum.robust_ms += t.robust_ms;
    sum.collision_ms += t.collision_ms;
    sum.camera_view_ms += t.camera_view_ms;
    sum.top_down_view_ms += t.top_down_view_ms;
    sum.cpu_ms += t.cpu_ms;
  }
  // Stage times are summed over both views (which run at once with 2 threads).
  const double n = static_cast<double>(state.iterations());
  state.counters["plane_ms"] = sum.plane_ms / n;
  state.counters["render_ms"] = sum.render_ms / n;
  state.counters["prepare_densify_ms"] = sum.prepare_ms / n;
  state.counters["normals_ms"] = sum.normals_ms / n;
  state.counters["planar_ms"] = sum.planar_ms / n;
  state.counters["robust_ms"] = sum.robust_ms / n;
  state.counters["collision_ms"] = sum.collision_ms / n;
  state.counters["camera_view_ms"] = sum.camera_view_ms / n;
  state.counters["top_down_view_ms"] = sum.top_down_view_ms / n;
  state.counters["process_cpu_ms"] = sum.cpu_ms / n;
  // Jobs of one view run by the other view's thread (work sharing, 2 threads).
  state.counters["lent_jobs"] = lent / n;
}

}  // namespace

BENCHMARK_CAPTURE(BM_PlanWithPose, camera, "camera")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_PlanWithPose, top_down, "top_down")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_PlanWithPose, both, "both")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Plan, downsample2, 2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Plan, full_resolution, 1)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
