// The simulator's truth of what the colour camera sees of a label: whole when
// its face looks at the camera, nothing when turned away, part of it behind
// something nearer (a pad), and the module's image size from the distance.
#include "label_truth.h"

#include <cmath>

#include <gtest/gtest.h>

#include "catalogue.h"
#include "world.h"

namespace checkout::robot_sim {
namespace {

// A 90 x 60 x 30 mm box 0.3 m before a camera at the origin looking along +z,
// its label on the local +z face, turned by `yaw` about the camera's y axis.
struct Scene {
  Label label;
  std::vector<Primitive> prims;
  Pinhole k{1600, 1200, 1300, 1300, 799.5, 599.5};

  explicit Scene(double yaw) {
    label.axis = 2;
    label.sign = -1;  // the face toward the camera at yaw 0 (local -z points at the eye)
    label.modules.assign(95, false);
    for (size_t i = 0; i < label.modules.size(); i += 2) label.modules[i] = true;
    Primitive box;
    box.type = Shape::kBox;
    box.half = {0.045, 0.030, 0.015};
    box.pos = {0, 0, 0.3};
    box.rot = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    box.bound = box.half.norm();
    box.label = &label;
    box.item = 0;
    prims.push_back(box);
  }
};

TEST(LabelTruth, AFacingLabelIsWholeAndATurnedAwayOneIsNot) {
  const Scene facing(0.0);
  const LabelSight s = label_sight(facing.prims, 0, Eigen::Isometry3d::Identity(), facing.k);
  EXPECT_TRUE(s.labelled);
  EXPECT_DOUBLE_EQ(s.best_row, 1.0);
  EXPECT_LT(s.facing_deg, 1.0);
  // 0.33 mm at 0.285 m with f = 1300 px: 1.5 px per module.
  EXPECT_NEAR(s.px_per_module, 1300 * 0.00033 / 0.285, 0.05);

  const Scene away(M_PI);
  const LabelSight t = label_sight(away.prims, 0, Eigen::Isometry3d::Identity(), away.k);
  EXPECT_TRUE(t.labelled);
  EXPECT_EQ(t.best_row, 0.0);
  EXPECT_EQ(t.px_per_module, 0.0);
  EXPECT_EQ(t.hidden_by, "the item itself");
  EXPECT_EQ(s.hidden_by, "");

  // Turned past kMaxFacingDeg the bars no longer count, though the face is in view.
  const Scene grazing(80 * M_PI / 180);
  EXPECT_EQ(label_sight(grazing.prims, 0, Eigen::Isometry3d::Identity(), grazing.k).best_row, 0.0);
}

TEST(LabelTruth, APadBeforeTheLabelHidesPartOfIt) {
  Scene s(0.0);
  Primitive pad;
  pad.type = Shape::kBox;
  pad.half = {0.012, 0.05, 0.004};  // 24 mm wide, over the label's middle
  pad.pos = {0, 0, 0.27};
  pad.bound = pad.half.norm();
  pad.item = -1;
  s.prims.push_back(pad);
  const LabelSight sight = label_sight(s.prims, 0, Eigen::Isometry3d::Identity(), s.k);
  EXPECT_GT(sight.best_row, 0.0);
  EXPECT_LT(sight.best_row, 1.0);
  EXPECT_EQ(sight.px_per_module, 0.0) << "the centre is behind the pad";
  EXPECT_EQ(sight.hidden_by, "another item") << "the pad here is a solid of no item, no hand part";
  s.prims.back().part = Part::kPadLeft;
  EXPECT_EQ(label_sight(s.prims, 0, Eigen::Isometry3d::Identity(), s.k).hidden_by, "pad");
}

TEST(LabelTruth, AnItemWithoutALabelSaysSo) {
  Scene s(0.0);
  s.prims[0].label = nullptr;
  EXPECT_FALSE(label_sight(s.prims, 0, Eigen::Isometry3d::Identity(), s.k).labelled);
  EXPECT_FALSE(label_sight(s.prims, 7, Eigen::Isometry3d::Identity(), s.k).labelled);
}

}  // namespace
}  // namespace checkout::robot_sim
