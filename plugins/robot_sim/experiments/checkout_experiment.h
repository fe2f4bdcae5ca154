#ifndef CHECKOUT_ROBOT_SIM_CHECKOUT_EXPERIMENT_H_
#define CHECKOUT_ROBOT_SIM_CHECKOUT_EXPERIMENT_H_

#include <cstdint>
#include <string>

#include "checkout/checkout_runner.h"

namespace checkout::robot_sim {

/// The paper's Tables II and III: a scene on the table, one full checkout by the
/// server's own CheckoutRunner; an item succeeds when it was bagged and its GTIN is
/// on the checkout's ledger lines.
struct CheckoutExperiment {
  std::string scenario = "single";
  int trials = 50;
  uint64_t seed = 1;  ///< scene seeds: seed * 100003 + trial
  std::string title;  ///< names the seeds and settings in the table's heading
  std::string json_path, png_dir, ledger_path;
};

/// Runs the trials through `runner` (whose driver is the robot_sim plugin) on `ledger`;
/// prints the table. Returns the number of successful items.
int run_checkout_experiment(const CheckoutExperiment& e, ledger::Ledger& ledger, runner::CheckoutRunner& runner,
                            host::RobotDriver& driver);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_CHECKOUT_EXPERIMENT_H_
