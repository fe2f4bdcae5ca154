// The overlay module checkout-grasp loads for --png: found by its entry point,
// and it draws the same PNG as write_overlay_png linked in.
#include "overlay_module.h"

#include <dlfcn.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "overlay.h"
#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

namespace fs = std::filesystem;

std::string file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

TEST(GraspKlingbeilOverlayModule, DrawsAsTheLinkedInOverlay) {
  ASSERT_EQ(fs::path(GRASP_KLINGBEIL_OVERLAY_MODULE).filename(), kOverlayModule);
  void* module = dlopen(GRASP_KLINGBEIL_OVERLAY_MODULE, RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(module, nullptr) << dlerror();
  const auto draw = reinterpret_cast<WriteOverlayFn>(dlsym(module, kOverlaySymbol));
  ASSERT_NE(draw, nullptr) << dlerror();

  const testing::SyntheticFrame s =
      testing::render(0.9, 43.0, testing::SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
  LoadedFrame frame;
  frame.width = s.width;
  frame.height = s.height;
  frame.xyz = s.xyz;
  frame.intrinsics = s.intrinsics;
  Planner planner{PlannerConfig{}};
  const std::vector<Grasp> grasps = planner.plan(frame.view());
  ASSERT_FALSE(grasps.empty());
  const fs::path dir = fs::temp_directory_path() / "grasp_klingbeil_overlay_module_test";
  fs::create_directories(dir);
  draw((dir / "module.png").string(), frame, grasps, "box", &planner.last_report(),
       &planner.config());
  write_overlay_png((dir / "linked.png").string(), frame, grasps, "box", &planner.last_report(),
                    &planner.config());
  const std::string a = file_bytes(dir / "module.png"), b = file_bytes(dir / "linked.png");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  // Its errors reach the caller.
  EXPECT_THROW(
      draw((dir / "no" / "such" / "dir.png").string(), frame, grasps, "", nullptr, nullptr),
      std::exception);
  dlclose(module);
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
