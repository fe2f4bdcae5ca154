#include "ranking.h"

namespace checkout::grasp_klingbeil {

int rank_class(const Grasp& g, const PlannerConfig& c, bool free_first) {
  const bool top = g.view == GraspView::kTopDown;
  // Inside the top-down free grasps: one reaching into what the camera could not
  // see (a neighbour's shadow, filled as table) after those that do not.
  const int unseen = top && g.collision_free && c.rank_clear_of_unseen && !g.clear_of_unseen;
  if (free_first) return (g.collision_free ? 0 : 4) + (top ? unseen : 2);
  if (top) return g.collision_free ? unseen : 3;
  return c.demote_colliding_top_down && g.collision_free ? 2 : 4;
}

bool ranks_before(const Grasp& a, const Grasp& b, const PlannerConfig& c, bool free_first) {
  const int ca = rank_class(a, c, free_first), cb = rank_class(b, c, free_first);
  if (ca != cb) return ca < cb;
  const bool a_centred = a.centre_offset <= c.max_centre_offset,
             b_centred = b.centre_offset <= c.max_centre_offset;
  if (a_centred != b_centred) return a_centred;
  if (a.closing_level != b.closing_level) return a.closing_level;
  return a.score > b.score;
}

}  // namespace checkout::grasp_klingbeil
