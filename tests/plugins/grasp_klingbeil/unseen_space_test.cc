// The space the oblique camera could not see, on analytic frames.
#include "unseen_space.h"

#include <cmath>

#include <gtest/gtest.h>

#include "planning_image.h"
#include "synthetic_frames.h"
#include "top_down_view.h"

namespace checkout::grasp_klingbeil {
namespace {

using testing::render;
using testing::SceneBox;
using testing::SyntheticFrame;

constexpr double kTilt = 43.0;  // the simulator's head camera, from straight down

// The top-down view's planning image as the planner builds it (reduced, densified).
struct TopDown {
  TopDownView view;
  PlanningImage img;
  Eigen::Vector3d camera;  // the real camera in the view's frame
};

TopDown top_down(const SyntheticFrame& f) {
  TopDown t;
  PlannerConfig c;
  t.view = render_top_down(f.xyz.data(), f.width, f.height, f.world_from_camera, f.intrinsics, c);
  c.max_hole_px = c.top_down_max_hole_px;
  t.img = make_planning_image_from_depth(t.view.depth.data(), t.view.width, t.view.height,
                                         t.view.intrinsics, c);
  densify(t.img, c);
  t.camera = t.view.pose.inverse() * f.world_from_camera.translation();
  return t;
}

// The planning pixel that looks at world (x, y, 0), and the world point a cloud holds there.
int pixel_of(const TopDown& t, double x, double y) {
  const Eigen::Vector3d c = t.view.pose.inverse() * Eigen::Vector3d(x, y, 0);
  const Intrinsics& k = t.img.intrinsics;
  const int u = static_cast<int>(std::lround(k.fx * c.x() / c.z() + k.cx));
  const int v = static_cast<int>(std::lround(k.fy * c.y() / c.z() + k.cy));
  return v * t.img.width + u;
}
Eigen::Vector3d world_at(const TopDown& t, const std::vector<float>& xyz, int i) {
  return t.view.pose * Eigen::Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
}

TEST(GraspKlingbeilUnseenSpace, AShadowHoldsWhatTheGrazingRayLeavesUnseen) {
  // The camera sits at negative world y: the 10 cm box hides the table behind it
  // (+y), about 9 cm of it; the hole filling makes that table.
  const SyntheticFrame f = render(0.9, kTilt, SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
  const TopDown t = top_down(f);
  const std::vector<float> unseen = unseen_space(t.img, t.camera, 0.004);
  const Eigen::Vector3d C = f.world_from_camera.translation();
  for (double behind : {0.01, 0.03, 0.05}) {
    const int i = pixel_of(t, 0.0, 0.025 + behind);
    ASSERT_LT(t.img.source[i], 0) << behind << " m behind the box is never measured";
    ASSERT_TRUE(t.img.valid(i));
    EXPECT_NEAR(world_at(t, t.img.xyz, i).z(), 0.0, 0.003) << "filled as table";
    // On the camera's ray over the box's far top edge, continued (the view's
    // pixel rays are not vertical: the point's own y, a few mm farther).
    const Eigen::Vector3d p = world_at(t, unseen, i);
    const double grazing = 0.10 - (p.y() - 0.025) * (C.z() - 0.10) / (0.025 - C.y());
    EXPECT_NEAR(p.z(), grazing, 0.004) << behind << " m behind the box";
    EXPECT_GT(p.z(), 0.10 - (behind + 0.015) * (C.z() - 0.10) / (0.025 - C.y()));
    EXPECT_NEAR(p.y(), 0.025 + behind, 0.012);
  }
  // Measured pixels keep their points: the box's top, the table beside it and
  // past the shadow.
  for (const auto& [x, y] : {std::pair{0.0, 0.0}, std::pair{0.15, 0.0}, std::pair{0.0, 0.16}}) {
    const int i = pixel_of(t, x, y);
    ASSERT_GE(t.img.source[i], 0);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(unseen[3 * i + a], t.img.xyz[3 * i + a]);
  }
}

TEST(GraspKlingbeilUnseenSpace, AnEmptyTableHidesNothing) {
  const SyntheticFrame f = render(0.9, kTilt, std::nullopt, std::nullopt);
  const TopDown t = top_down(f);
  const std::vector<float> unseen = unseen_space(t.img, t.camera, 0.004);
  ASSERT_EQ(unseen.size(), t.img.xyz.size());
  int filled = 0;
  for (int i = 0; i < t.img.width * t.img.height; ++i) {
    if (!t.img.valid(i)) continue;
    filled += t.img.source[i] < 0;
    EXPECT_EQ(unseen[3 * i + 2], t.img.xyz[3 * i + 2]) << "pixel " << i;
  }
  EXPECT_GT(filled, 0) << "the sparse far table has gaps the fill closed";
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
