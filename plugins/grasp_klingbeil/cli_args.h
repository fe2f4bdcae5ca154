// Command-line values shared by checkout-grasp and checkout-grasp-eval: the
// camera pose, the planner configuration and the workspace box.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_CLI_ARGS_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_CLI_ARGS_H_

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "planner_config.h"

namespace checkout::grasp_klingbeil {

/// A bad command-line value; what() names the option.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Comma-separated numbers, exactly `count` of them.
/// @throws UsageError naming `flag` otherwise.
std::vector<double> parse_numbers(const std::string& flag, const std::string& text, size_t count);

/// "x,y,z,qw,qx,qy,qz" (the camera optical frame in the base frame), or the path
/// of a JSON file {"position": [x, y, z], "orientation": [w, x, y, z]}.
/// @throws UsageError for a malformed value, a file that cannot be read or a
///   quaternion that is not unit length (within 1e-3).
Eigen::Isometry3d parse_camera_pose(const std::string& text);

/// A JSON object (text starting with '{') or the path of a file holding one,
/// over the defaults; every planner key is accepted.
/// @throws UsageError for an unreadable file; std::invalid_argument (naming the
///   key) for a bad configuration.
PlannerConfig parse_config(const std::string& text);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_CLI_ARGS_H_
