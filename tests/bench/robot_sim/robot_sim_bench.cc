// Speed of the simulated cell: one noisy depth frame, one 2 MP colour frame, one
// grasp trial (scene drop and settle, approach, close, lift 20 cm, hold 1 s).
#include <benchmark/benchmark.h>

#include "scene.h"
#include "sim_robot.h"

namespace checkout::robot_sim {
namespace {

void BM_DepthFrameWithNoise(benchmark::State& state) {
  SimRobot robot(SimConfig{});
  robot.reset_scene(SceneSpec{"very-cluttered", 3, {}});
  DepthImage img;
  for (auto _ : state) {
    robot.capture(&img);
    benchmark::DoNotOptimize(img.xyz.data());
  }
}
BENCHMARK(BM_DepthFrameWithNoise)->Unit(benchmark::kMillisecond);

// Top-down grasp at the item's centre, closing along its shorter horizontal side.
GraspCommand centre_grasp(const World& w) {
  const Eigen::Isometry3d p = w.item_pose(0);
  const Item& it = w.item(0);
  GraspCommand g;
  Eigen::Vector3d y = p.linear().col(0);
  y.z() = 0;
  if (y.norm() < 0.1) y = Eigen::Vector3d::UnitY();
  g.pose.linear().col(0) = -Eigen::Vector3d::UnitZ();
  g.pose.linear().col(1) = y.normalized();
  g.pose.linear().col(2) = g.pose.linear().col(0).cross(g.pose.linear().col(1));
  g.pose.translation() = p.translation();
  g.spread = 2 * support(it, p.linear(), g.pose.linear().col(1));
  g.grasp_depth = std::min(0.03, support(it, p.linear(), Eigen::Vector3d::UnitZ()));
  return g;
}

// state.range(0) = 1: the crop around the item and hand (color_crop), else the whole frame.
void BM_ColorFrame2MP(benchmark::State& state) {
  SimConfig config;
  config.color_crop = state.range(0) == 1;
  SimRobot robot(config);
  robot.reset_scene(SceneSpec{"single", 2, {"soap_bar"}});
  robot.execute_grasp(centre_grasp(robot.world()));
  robot.lift();
  ColorImage img;
  robot.present(0.0, false, &img);
  // Render only: the same held pose, one frame per iteration.
  const std::vector<Primitive> prims = primitives_of(robot.world());
  NoiseKey key{1, 0};
  for (auto _ : state) {
    robot.color_camera().render(prims, key, &img);
    ++key.frame;
    benchmark::DoNotOptimize(img.rgb.data());
  }
}
BENCHMARK(BM_ColorFrame2MP)->ArgName("crop")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_GraspTrial(benchmark::State& state) {
  SimRobot robot(SimConfig{});
  uint64_t seed = 1;
  for (auto _ : state) {
    robot.reset_scene(SceneSpec{"single", seed++, {"tums"}});
    const Outcome o = robot.execute_grasp(centre_grasp(robot.world()));
    if (o.result == GraspResult::kHeld) benchmark::DoNotOptimize(robot.lift());
  }
}
BENCHMARK(BM_GraspTrial)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace checkout::robot_sim

BENCHMARK_MAIN();
