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

TEST(GraspFaces, SamePairByWidthAndAxis) {
  const FacePair a{0.05, FaceAxis::kAlong}, b{0.055, FaceAxis::kAlong}, c{0.05, FaceAxis::kAcross},
      d{0.065, FaceAxis::kUnknown}, e{0.052, FaceAxis::kUnknown};
  EXPECT_TRUE(same_face_pair(a, b, 0.008));
  EXPECT_FALSE(same_face_pair(a, c, 0.008));  // a lying cylinder: mantle vs ends
  EXPECT_FALSE(same_face_pair(a, d, 0.008));
  EXPECT_TRUE(same_face_pair(c, e, 0.008));  // the axis unknown: the width decides
  EXPECT_EQ(to_json(c)["axis"], "across");
}

TEST(UnreadGrasps, RemembersAPairAtItsSpotUntilAnItemThereIsBagged) {
  UnreadGrasps unread(0.06, 0.008);
  EXPECT_TRUE(unread.empty());
  unread.add({0.5, 0.0}, {0.05, FaceAxis::kAlong});
  EXPECT_TRUE(unread.tried({0.53, 0.02}, {0.052, FaceAxis::kAlong}));
  EXPECT_FALSE(unread.tried({0.53, 0.02}, {0.05, FaceAxis::kAcross}));  // another pair
  EXPECT_FALSE(unread.tried({0.6, 0.0}, {0.05, FaceAxis::kAlong}));     // another item
  EXPECT_EQ(unread.near({0.5, 0.05}).size(), 1u);
  unread.forget_near({0.7, 0.0});
  EXPECT_TRUE(unread.tried({0.5, 0.0}, {0.05, FaceAxis::kAlong}));
  unread.forget_near({0.52, 0.0});
  EXPECT_TRUE(unread.empty());
}

TEST(ChooseGrasp, PassesOverAPairTriedUnreadAtItsSpotButNotOntoACollidingGrasp) {
  auto g = [](double x, int free) {
    checkout_grasp c{};
    c.pose.position[0] = x;
    c.collision_free = free;
    return c;
  };
  const FacePair along{0.05, FaceAxis::kAlong}, across{0.03, FaceAxis::kAcross};
  UnreadGrasps unread(0.06, 0.008);
  const std::vector<checkout_grasp> grasps{g(0.5, 1), g(0.5, 0), g(0.7, 1), g(0.5, 1)};
  const std::vector<FacePair> faces{along, across, along, across};
  const std::vector<bool> all(4, true);
  EXPECT_EQ(choose_grasp(grasps, faces, all, unread), 0);
  unread.add({0.5, 0.0}, along);
  // Not the colliding grasp across the other pair: the free one on another item.
  EXPECT_EQ(choose_grasp(grasps, faces, all, unread), 2);
  EXPECT_EQ(choose_grasp(grasps, faces, {true, true, false, true}, unread), 3);
  // Only tried pairs left: the best usable grasp.
  unread.add({0.5, 0.0}, across);
  EXPECT_EQ(choose_grasp(grasps, faces, {false, true, false, true}, unread), 1);
  EXPECT_EQ(choose_grasp(grasps, faces, std::vector<bool>(4, false), unread), -1);
}

}  // namespace
}  // namespace checkout::runner
