// Where to push when the planner finds no grasp on a table that is not empty
// (issue 11, item 3): items pushed together make one raised outline too wide for
// the hand. The push sweeps the outline's end sideways, away from the rest,
// toward the middle of the workspace. An outline the frame's border cuts is an
// item lying partly out of view, where nothing of it can be grasped: the push
// then comes from beyond the border and brings it into view. From the depth
// frame alone.
#ifndef CHECKOUT_SERVER_CHECKOUT_PUSH_PLAN_H_
#define CHECKOUT_SERVER_CHECKOUT_PUSH_PLAN_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "checkout/plugin.h"
#include "checkout/table_check.h"

namespace checkout::runner {

/// Options of the push (config keys under runner.push).
struct PushConfig {
  /// Pushes per stretch without a bagged item; 0 = never push.
  int max_pushes = 2;
  /// The fingertips start this far outside the outline (m).
  double clearance_m = 0.03;
  /// How far past the outline's far side the fingertips travel (m).
  double overtravel_m = 0.03;
  /// An item cut by the frame's border: how far beyond the border, at most, the
  /// fingertips start (they stay inside the workspace), and so how much of the
  /// item out of view the push can bring into it (m).
  double into_view_reach_m = 0.25;
};

/// @throws std::invalid_argument naming an unknown key or a value out of range.
void apply_json(const nlohmann::json& j, PushConfig& c);
nlohmann::json to_json(const PushConfig& c);

/// A push and what it aims at, for the ledger event.
struct PushPlan {
  checkout_push push{};
  nlohmann::json why;
};

/// The push for the `attempt`-th try, or nullopt when there is no outline. With
/// an outline the frame's border cuts (at least 3 of its points on the border;
/// the one with most), the push into view: from the cut points' middle straight
/// back, away from the rest of the outline, to the workspace's edge (at most
/// `into_view_reach_m`), then forward past the outline's far side. Else, and when
/// the workspace ends within `clearance_m` of the border: the sideways sweep of an
/// end of the largest outline, alternating between its two ends.
/// @pre `blobs` come from check_table with `table`.
/// With `target` (one of `blobs`), that outline is pushed instead of the one
/// chosen above; the hand's way down is still checked against every outline.
std::optional<PushPlan> plan_push(const std::vector<TableBlob>& blobs,
                                  const TableCheckConfig& table, const PushConfig& config,
                                  int attempt, const TableBlob* target = nullptr);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_PUSH_PLAN_H_
