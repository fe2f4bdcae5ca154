// Planar grasps (paper III-A.1) on hand-made depth images.
#include "planar_grasps.h"

#include <vector>

#include <gtest/gtest.h>

#include "planning_image.h"
#include "search_lines.h"

namespace checkout::grasp_klingbeil {
namespace {

// A view straight down, 1 mm a pixel at 0.9 m: rows hold a 50 mm shoulder
// (0.935 m away) left of a 14 px cap (0.900 m) and, right of the cap, what the
// hole filling made of the cap's shadow on the far side: the table (1.0 m).
PlanningImage cap_beside_shoulder() {
  PlanningImage img;
  img.width = 60;
  img.height = 20;
  img.intrinsics = {900, 900, 29.5, 9.5};
  img.xyz.resize(3 * img.width * img.height);
  img.source.assign(img.width * img.height, 0);
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const float z = u < 10 ? 1.0f : u < 25 ? 0.935f : u < 39 ? 0.900f : 1.0f;
      float* p = &img.xyz[3 * (v * img.width + u)];
      p[0] = static_cast<float>((u - img.intrinsics.cx) / img.intrinsics.fx) * z;
      p[1] = static_cast<float>((v - img.intrinsics.cy) / img.intrinsics.fy) * z;
      p[2] = z;
    }
  return img;
}

// The fingers of a parallel gripper reach one level: a finger sliding down a
// hidden side stops tip_overshoot + 2 mm short of what stands beside either
// contact, here the shoulder seen beside one side only.
TEST(GraspKlingbeilPlanarGrasps, BothContactsStopAboveWhatStandsBesideEither) {
  PlannerConfig c;
  c.desired_grasp_depth = 0.032;  // the top-down view's
  const PlanningImage img = cap_beside_shoulder();
  const std::vector<float> edges = occluding_edge_normals(img, c);
  const std::vector<float> normals(3 * img.width * img.height, 0.f);  // none: edges only
  const SearchLines lines(img.width, img.height, 90.0);
  const AnglePlanarGrasps found = find_planar_grasps(img, normals, edges, lines, c);
  int across_cap = 0;
  for (const PlanarGrasp& g : found.grasps) {
    if (g.spread > 0.02) continue;  // the cap is 14 mm across
    ++across_cap;
    const float stop = 0.935f - static_cast<float>(c.tip_overshoot) - 0.002f;
    EXPECT_NEAR(g.ci[2], stop, 1e-4);
    EXPECT_NEAR(g.cj[2], stop, 1e-4) << "the far finger slid down to " << g.cj[2];
  }
  EXPECT_GT(across_cap, 0);
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
