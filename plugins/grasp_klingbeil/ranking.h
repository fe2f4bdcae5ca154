// The final order of the grasps of both views (step 7's ranking): classes by the
// collision verdicts and the view, the paper's J_G inside each class.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_RANKING_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_RANKING_H_

#include "planner.h"
#include "planner_config.h"

namespace checkout::grasp_klingbeil {

/// The class of a grasp, lower first. With `free_first` (rank_collision_free_first,
/// or the table found in the frame): collision-free before colliding, then
/// top-down before camera-view. Else: top-down collision-free grasps, then
/// (demote_colliding_top_down) camera-view collision-free ones, then top-down
/// colliding ones, then the camera view's others: a free grasp, on another item
/// if need be, before a top-down one the boxes find colliding (from above the
/// boxes are a faithful model). Inside the top-down collision-free grasps, with
/// rank_clear_of_unseen, those clear of the unseen space come first.
int rank_class(const Grasp& g, const PlannerConfig& config, bool free_first);

/// Whether `a` ranks before `b`: by rank_class, then centred on the item's weight
/// (centre_offset <= max_centre_offset), then level closing, then J_G (score).
/// A strict weak order (for std::stable_sort).
bool ranks_before(const Grasp& a, const Grasp& b, const PlannerConfig& config, bool free_first);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_RANKING_H_
