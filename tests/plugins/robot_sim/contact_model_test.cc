// The contact-mechanics estimates behind the items' torsional and rolling friction.
#include "contact_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace checkout::robot_sim::contact {
namespace {

TEST(ContactModelTest, FlatSquarePatchHoldsItsMeanRadius) {
  // Mean distance of a unit square's points from its centre: (sqrt 2 + asinh 1) / 6.
  const double mean = (std::sqrt(2.0) + std::asinh(1.0)) / 6;
  EXPECT_NEAR(flat_patch_spin(1.0, 0.02, 0.02), 0.02 * mean, 1e-7);
  EXPECT_NEAR(flat_patch_spin(0.5, 0.02, 0.02), 0.5 * 0.02 * mean, 1e-7);
  // Longer patches hold more.
  EXPECT_GT(flat_patch_spin(0.5, 0.023, 0.030), flat_patch_spin(0.5, 0.023, 0.023));
}

TEST(ContactModelTest, HertzLineContactOfThePadOnABottle) {
  // 33 mm radius, 40 N over 23 mm of a 5 MPa rubber pad: b = sqrt(4 F R / (pi L E*)).
  const double b = line_half_width(40, 0.033, 0.023);
  EXPECT_NEAR(b, std::sqrt(4 * 40 * 0.033 / (M_PI * 0.023 * 5e6 / 0.75)), 1e-12);
  EXPECT_GT(b, 0.002);
  EXPECT_LT(b, 0.005);
  EXPECT_NEAR(line_spin(0.45, 0.023), 0.45 * 0.023 / 4, 1e-12);
}

TEST(ContactModelTest, LineContactHoldsLessThanAFlatFaceAndMoreThanAPoint) {
  ItemPart box, cyl, tip;
  box.shape = Shape::kBox;
  box.half = {0.047, 0.031, 0.017};
  cyl.shape = Shape::kCylinder;
  cyl.half = {0.033, 0.075, 0};
  tip.shape = Shape::kCapsule;
  tip.half = {0.025, 0.001, 0};
  const PartContact f = part_contact(box, 0.5), l = part_contact(cyl, 0.5),
                    p = part_contact(tip, 0.5);
  EXPECT_GT(f.spin, l.spin);
  EXPECT_GT(l.spin, p.spin);
  EXPECT_EQ(f.roll, 0.0);
  EXPECT_GT(l.roll, 0.0);
  EXPECT_STREQ(p.model, "point");
  // The old uniform 0.004 m was above what a line contact on a bottle holds.
  EXPECT_LT(l.spin, 0.004);
}

}  // namespace
}  // namespace checkout::robot_sim::contact
