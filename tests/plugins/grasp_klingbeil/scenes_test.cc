// The "Done when" criteria on the real DEV scenes in ../shared/data/scenes.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "frame_io.h"
#include "overlay.h"
#include "planner.h"
#include "scene_check.h"

namespace checkout::grasp_klingbeil {
namespace {

namespace fs = std::filesystem;

const char* kScenes = "../shared/data/scenes";

TEST(GraspKlingbeilScenes, TopGraspsLandOnObjects) {
  if (!fs::is_directory(kScenes)) GTEST_SKIP() << "no scene data at " << kScenes << " (run from the repo root)";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kScenes))
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) GTEST_SKIP() << "no .pcd scenes in " << kScenes;
  const fs::path pictures = fs::path(CHECKOUT_BINARY_DIR) / "grasp_klingbeil_overlays";
  fs::create_directories(pictures);

  Planner planner(PlannerConfig{});
  int labelled = 0, labelled_same = 0, top5 = 0, top5_on = 0, top1_free = 0;
  std::printf("%-38s %-6s %-7s %-9s %-6s %-8s %s\n", "scene", "truth", "grasps", "top1 ids", "on obj", "top5 on",
              "ms");
  for (const fs::path& p : files) {
    const LoadedFrame frame = load_frame(p.string(), std::nullopt);
    const SceneTruth truth = scene_truth(frame);
    const std::vector<Grasp> grasps = planner.plan(frame.view());
    write_overlay_png((pictures / (p.stem().string() + ".png")).string(), frame, grasps, p.filename().string(),
                      &planner.last_report(), &planner.config());
    // Every DEV scene has a support surface (a table; the floor in the milk scene).
    EXPECT_TRUE(planner.last_report().plane_estimated) << p.filename() << ": " << planner.last_report().support.note;
    ASSERT_FALSE(grasps.empty()) << p.filename();
    top1_free += grasps.front().collision_free;
    const GraspCheck top = check_grasp(truth, frame, grasps.front());
    EXPECT_TRUE(top.on_object) << p.filename() << ": top grasp contacts on " << top.object[0] << ", "
                               << top.object[1];
    if (truth.from_labels) {
      ++labelled;
      labelled_same += top.same_object;
    }
    int on = 0, n = 0;
    for (size_t r = 0; r < std::min<size_t>(5, grasps.size()); ++r, ++n) on += check_grasp(truth, frame, grasps[r]).on_object;
    top5 += n;
    top5_on += on;
    std::printf("%-38s %-6s %-7zu %3d,%-5d %-6s %d/%-6d %.1f\n", p.filename().c_str(),
                truth.from_labels ? "labels" : "planes", grasps.size(), top.object[0], top.object[1],
                top.on_object ? "yes" : "no", on, n, planner.last_report().times.total_ms);
  }
  std::printf("labelled top-1 on one object %d/%d, top-5 on objects %d/%d, top-1 collision-free %d/%zu; overlays in %s\n",
              labelled_same, labelled, top5_on, top5, top1_free, files.size(), pictures.c_str());
  // Done when: at least 11 of the 12 mOSD scenes (all but one in general).
  EXPECT_GE(labelled_same, labelled - 1);
  EXPECT_GE(10 * top5_on, 9 * top5) << "top-5 on objects " << top5_on << "/" << top5;
  // Issue 12: top-1 collision-free by the planner's own gripper model in 12 of 14.
  EXPECT_GE(7 * top1_free, 6 * static_cast<int>(files.size())) << "top-1 collision-free " << top1_free;
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
