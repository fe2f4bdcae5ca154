#ifndef CHECKOUT_ROBOT_SIM_GRASP_EXPERIMENT_H_
#define CHECKOUT_ROBOT_SIM_GRASP_EXPERIMENT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "checkout/grasp_signals.h"
#include "plugin_host/plugin_host.h"

namespace checkout::robot_sim {

/// The paper's Table I protocol: one item on the table at a random pose, one depth
/// frame, the planner's best grasp executed and lifted; success = the simulator's
/// judge says HELD after the lift and 1 s hold (rose with the hand, turned at most
/// kMaxHeldRotationDeg in it). The "believed" column is what the runner would infer:
/// runner::judge_closed after the close and judge_holding after the lift, on the
/// driver's gripper signals with `signals` (the driver's own verdict only for a
/// driver without signals).
struct GraspExperiment {
  std::vector<std::string> items;  ///< catalogue names
  int trials = 20;
  uint64_t seed = 1;               ///< scene seeds: seed * 100003 + item index * 1000 + trial
  std::string title;               ///< names the seeds and settings in the table's heading
  int attempts = 1;                ///< grasps tried per trial (next best after a failure)
  uint32_t top_n = 8;
  std::string json_path, png_dir;  ///< optional outputs
  runner::GraspSignalConfig signals;  ///< the runner's thresholds (checkoutd's defaults)
};

/// Runs the experiment with a loaded driver and planner; prints the table to stdout.
/// Returns the number of successes. @throws host::PluginError on plugin errors.
int run_grasp_experiment(const GraspExperiment& e, host::RobotDriver& driver, host::GraspPlanner& planner);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_GRASP_EXPERIMENT_H_
