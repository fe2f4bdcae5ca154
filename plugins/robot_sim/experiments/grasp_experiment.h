#ifndef CHECKOUT_ROBOT_SIM_GRASP_EXPERIMENT_H_
#define CHECKOUT_ROBOT_SIM_GRASP_EXPERIMENT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "plugin_host/plugin_host.h"

namespace checkout::robot_sim {

/// The paper's Table I protocol: one item on the table at a random pose, one depth
/// frame, the planner's best grasp executed and lifted; success = still held after
/// the lift and 1 s hold.
struct GraspExperiment {
  std::vector<std::string> items;  ///< catalogue names
  int trials = 20;
  uint64_t seed = 1;
  int attempts = 1;                ///< grasps tried per trial (next best after a failure)
  uint32_t top_n = 8;
  std::string json_path, png_dir;  ///< optional outputs
};

/// Runs the experiment with a loaded driver and planner; prints the table to stdout.
/// Returns the number of successes. @throws host::PluginError on plugin errors.
int run_grasp_experiment(const GraspExperiment& e, host::RobotDriver& driver, host::GraspPlanner& planner);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_GRASP_EXPERIMENT_H_
