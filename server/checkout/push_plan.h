// Where to push when the planner finds no grasp on a table that is not empty
// (issue 11, item 3): items pushed together make one raised outline too wide for
// the hand. The push sweeps the outline's end sideways, away from the rest,
// toward the middle of the workspace. From the depth frame alone.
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
};

/// @throws std::invalid_argument naming an unknown key or a value out of range.
void apply_json(const nlohmann::json& j, PushConfig& c);
nlohmann::json to_json(const PushConfig& c);

/// A push and what it aims at, for the ledger event.
struct PushPlan {
  checkout_push push{};
  nlohmann::json why;
};

/// The push for the `attempt`-th try (0, 1, ...: alternating between the two ends
/// of the largest outline), or nullopt when there is no outline.
/// @pre `blobs` come from check_table with `table`.
std::optional<PushPlan> plan_push(const std::vector<TableBlob>& blobs,
                                  const TableCheckConfig& table, const PushConfig& config,
                                  int attempt);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_PUSH_PLAN_H_
