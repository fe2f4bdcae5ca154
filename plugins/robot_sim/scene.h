#ifndef CHECKOUT_ROBOT_SIM_SCENE_H_
#define CHECKOUT_ROBOT_SIM_SCENE_H_

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "world.h"

namespace checkout::robot_sim {

/// What reset_scene builds: {"scenario": "single|cluttered|very-cluttered", "seed": N,
/// "items": [names]} (items optional: otherwise drawn from the catalogue by the seed).
struct SceneSpec {
  std::string scenario = "single";
  uint64_t seed = 1;
  std::vector<std::string> items;
  /// Parses the JSON text. @throws std::invalid_argument naming the bad field.
  static SceneSpec parse(const std::string& json);
};

/// Catalogue indices for a spec: the named items, or 1 / 3-5 / 5-7 distinct random ones.
/// @throws std::invalid_argument for an unknown scenario or item name.
std::vector<int> choose_items(const SceneSpec& spec, const Catalogue& catalogue, std::mt19937_64& rng);

/// Half extent of an item along unit world direction `n` at orientation `rot`
/// (support function of the solid about its centre).
double support(const Item& item, const Eigen::Matrix3d& rot, const Eigen::Vector3d& n);

/// Drops the world's items on the table as the scenario asks (single at a random pose;
/// cluttered touching; very-cluttered touching and stacked) and lets them settle.
/// Items that fall off the table are parked. Returns the settle time in seconds.
double build_scene(World& world, const SceneSpec& spec, std::mt19937_64& rng);

/// An item centred at `p` has left the table: below its top or beyond its edges.
bool off_table(const Eigen::Vector3d& p);

/// Steps until every item rests (speed < 3 mm/s for 0.1 s) or `max_s` passes;
/// parks items that left the table. `damped` bleeds 2 % of the items' velocity per
/// step, as a hand setting items down would (MuJoCo's condim 4 has no rolling
/// friction, so a dropped lying cylinder would otherwise roll off the table).
/// Returns the simulated time spent.
double settle(World& world, double max_s = 3.0, bool damped = false);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_SCENE_H_
