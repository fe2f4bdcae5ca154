// The final ranking's classes, on hand-made grasps.
#include "ranking.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

namespace checkout::grasp_klingbeil {
namespace {

Grasp grasp(GraspView view, bool free, bool clear, double score, int id) {
  Grasp g;
  g.view = view;
  g.collision_free = free;
  g.clear_of_unseen = clear;
  g.score = score;
  g.position.x() = id;  // names the grasp
  return g;
}

std::vector<int> ranked(std::vector<Grasp> grasps, const PlannerConfig& c, bool free_first) {
  std::stable_sort(grasps.begin(), grasps.end(), [&](const Grasp& a, const Grasp& b) {
    return ranks_before(a, b, c, free_first);
  });
  std::vector<int> ids;
  for (const Grasp& g : grasps) ids.push_back(static_cast<int>(g.position.x()));
  return ids;
}

constexpr GraspView kTop = GraspView::kTopDown, kCam = GraspView::kCamera;

// Clutter: the best top-down grasps by J_G collide with a neighbour or reach into
// its shadow; a free camera-view grasp (on another item) and a top-down grasp
// clear of everything stand lower by J_G.
std::vector<Grasp> clutter() {
  return {grasp(kTop, false, false, 90, 1), grasp(kTop, true, false, 80, 2),
          grasp(kCam, true, false, 70, 3),  grasp(kTop, true, true, 60, 4),
          grasp(kCam, false, false, 95, 5), grasp(kTop, true, true, 65, 6)};
}

TEST(GraspKlingbeilRanking, AClearGraspOnAnotherItemBeforeAColliding) {
  const PlannerConfig c;
  // Top-down clear of the unseen space (J_G order: 6 before 4), top-down free
  // but reaching into a shadow, the free camera-view grasp, then the colliding.
  EXPECT_EQ(ranked(clutter(), c, false), (std::vector<int>{6, 4, 2, 3, 1, 5}));
}

TEST(GraspKlingbeilRanking, EachRuleIsAConfigKeyAndOffGivesTheOldOrder) {
  PlannerConfig c;
  c.rank_clear_of_unseen = false;
  c.demote_colliding_top_down = false;
  // The planner before: every top-down grasp first, free before colliding, J_G
  // inside; the camera view's after, by J_G whatever their verdict.
  EXPECT_EQ(ranked(clutter(), c, false), (std::vector<int>{2, 6, 4, 1, 5, 3}));
  c.demote_colliding_top_down = true;
  EXPECT_EQ(ranked(clutter(), c, false), (std::vector<int>{2, 6, 4, 3, 1, 5}));
  EXPECT_FALSE(
      config_from_json(R"({"demote_colliding_top_down": false})").demote_colliding_top_down);
  EXPECT_FALSE(config_from_json(R"({"rank_clear_of_unseen": false})").rank_clear_of_unseen);
  EXPECT_THROW(config_from_json(R"({"unseen_height_margin": -0.001})"), std::invalid_argument);
}

TEST(GraspKlingbeilRanking, FreeFirstKeepsTheViewOrderInsideEachVerdict) {
  const PlannerConfig c;
  EXPECT_EQ(ranked(clutter(), c, true), (std::vector<int>{6, 4, 2, 3, 1, 5}));
  // Colliding: top-down before camera-view.
  EXPECT_EQ(ranked({grasp(kCam, false, false, 99, 1), grasp(kTop, false, false, 1, 2)}, c, true),
            (std::vector<int>{2, 1}));
}

TEST(GraspKlingbeilRanking, InsideAClassCentredThenLevelThenScore) {
  const PlannerConfig c;
  Grasp off = grasp(kTop, true, true, 99, 1);
  off.centre_offset = c.max_centre_offset + 0.01;
  Grasp tilted = grasp(kTop, true, true, 98, 2);
  tilted.closing_level = false;
  const Grasp best = grasp(kTop, true, true, 50, 3), next = grasp(kTop, true, true, 40, 4);
  EXPECT_EQ(ranked({off, tilted, next, best}, c, false), (std::vector<int>{3, 4, 2, 1}));
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
