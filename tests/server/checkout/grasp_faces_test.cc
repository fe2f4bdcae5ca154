#include "checkout/grasp_faces.h"

#include <gtest/gtest.h>

#include "server/checkout/table_frames.h"

namespace checkout::runner {
namespace {

using testing::pixel_of;
using testing::TableFrame;

// A grasp at (x, y) with the given closing axis and spread, contacts drawn 1 px apart.
checkout_grasp grasp_at(double x, double y, double cx, double cy, double spread) {
  checkout_grasp g{};
  g.pose.position[0] = x;
  g.pose.position[1] = y;
  g.closing[0] = cx;
  g.closing[1] = cy;
  g.spread = spread;
  double u = 0, v = 0;
  pixel_of(x, y, &u, &v);
  g.contact_px[0][0] = u - 1;
  g.contact_px[1][0] = u + 1;
  g.contact_px[0][1] = g.contact_px[1][1] = v;
  return g;
}

FacePair pair_on(const TableFrame& fr, const checkout_grasp& g) {
  std::vector<TableBlob> blobs;
  check_table(fr.f, {}, &blobs);
  return face_pair_of(g, fr.f, blobs);
}

TEST(GraspFaces, TheClosingAxisAgainstTheItemsLongAxis) {
  // A box 8 cm along x, 3 cm along y, 5 cm high.
  const TableFrame fr(
      [](double x, double y) {
        return std::abs(x - 0.6) < 0.04 && std::abs(y) < 0.015 ? 0.05 : 0.0;
      },
      0.001, 1);
  const FacePair across = pair_on(fr, grasp_at(0.6, 0, 0, 1, 0.03));
  EXPECT_EQ(across.axis, FaceAxis::kAcross);
  EXPECT_DOUBLE_EQ(across.width_m, 0.03);
  EXPECT_EQ(pair_on(fr, grasp_at(0.6, 0, 1, 0, 0.08)).axis, FaceAxis::kAlong);
  // 30 deg off the long axis is still along it; 60 deg is across.
  EXPECT_EQ(pair_on(fr, grasp_at(0.6, 0, std::cos(0.52), std::sin(0.52), 0.08)).axis,
            FaceAxis::kAlong);
  EXPECT_EQ(pair_on(fr, grasp_at(0.6, 0, std::cos(1.05), std::sin(1.05), 0.04)).axis,
            FaceAxis::kAcross);
}

TEST(GraspFaces, NoLongAxisOnASquareOrOffTheOutline) {
  const TableFrame fr(
      [](double x, double y) {
        return std::abs(x - 0.6) < 0.02 && std::abs(y) < 0.02 ? 0.05 : 0.0;
      },
      0.001, 2);
  EXPECT_EQ(pair_on(fr, grasp_at(0.6, 0, 0, 1, 0.04)).axis, FaceAxis::kUnknown);
  EXPECT_EQ(pair_on(fr, grasp_at(0.66, 0.1, 0, 1, 0.04)).axis, FaceAxis::kUnknown);
}

TEST(GraspFaces, WhereAlongTheLongAxisTheGraspIs) {
  // A tube 11 cm along x, 3 cm across; beyond a 1 cm gap a box the same blob
  // reaches by a bridge outside the tube's strip (a neighbour in clutter).
  const TableFrame fr(
      [](double x, double y) {
        if (std::abs(x - 0.6) < 0.055 && std::abs(y) < 0.015) return 0.03;
        if (x > 0.665 && x < 0.70 && std::abs(y) < 0.04) return 0.04;
        if (x > 0.63 && x < 0.70 && y > 0.025 && y < 0.04) return 0.04;
        return 0.0;
      },
      0.001, 3);
  const FacePair middle = pair_on(fr, grasp_at(0.6, 0, 0, 1, 0.03));
  EXPECT_EQ(middle.axis, FaceAxis::kAcross);
  EXPECT_NEAR(middle.length_m, 0.11, 0.01);  // the box beyond the gap is not the tube
  EXPECT_LT(middle.end_share, 0.1);
  const FacePair end = pair_on(fr, grasp_at(0.56, 0, 0, 1, 0.03));
  EXPECT_NEAR(end.length_m, 0.11, 0.01);
  EXPECT_NEAR(end.end_share, 0.73, 0.1);
  EXPECT_EQ(to_json(end)["end_share"], end.end_share);

  // The regrasp near an end: a 37 g tube (0.36 N) last held in the middle.
  EXPECT_TRUE(suits_an_end_regrasp(end, middle, 0.36));
  EXPECT_FALSE(suits_an_end_regrasp(middle, middle, 0.36));  // the middle again
  EXPECT_FALSE(suits_an_end_regrasp(end, end, 0.36));        // an end was tried
  EXPECT_FALSE(suits_an_end_regrasp(end, middle, 0));        // weight unknown
  EXPECT_FALSE(suits_an_end_regrasp(end, middle, 1.9));      // 190 g x 40 mm: it turns
  // Closing along the axis (across the ends) is no grasp of the mantle.
  EXPECT_FALSE(suits_an_end_regrasp(pair_on(fr, grasp_at(0.56, 0, 1, 0, 0.08)), middle, 0.36));
  // A short outline has no end to speak of; a 45 mm bottle is not thin.
  EXPECT_FALSE(suits_an_end_regrasp({0.03, FaceAxis::kAcross, 0.06, 0.8}, middle, 0.36));
  EXPECT_FALSE(suits_an_end_regrasp({0.045, FaceAxis::kAcross, 0.13, 0.7}, middle, 0.36));
}

TEST(GraspFaces, SamePairByWidthAndAxis) {
  const FacePair a{0.05, FaceAxis::kAlong}, b{0.055, FaceAxis::kAlong}, c{0.05, FaceAxis::kAcross},
      d{0.065, FaceAxis::kUnknown}, e{0.052, FaceAxis::kUnknown};
  EXPECT_TRUE(same_face_pair(a, b, 0.008));
  EXPECT_FALSE(same_face_pair(a, c, 0.008));  // a lying cylinder: mantle vs ends
  EXPECT_FALSE(same_face_pair(a, d, 0.008));
  EXPECT_TRUE(same_face_pair(c, e, 0.008));  // the axis unknown: the width decides
  EXPECT_EQ(to_json(c)["axis"], "across");
}

}  // namespace
}  // namespace checkout::runner
