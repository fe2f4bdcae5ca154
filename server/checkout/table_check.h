// "Is the table clear?" from a depth frame alone: nothing rising above the table
// plane inside the workspace. No driver knowledge of where items are.
#ifndef CHECKOUT_SERVER_CHECKOUT_TABLE_CHECK_H_
#define CHECKOUT_SERVER_CHECKOUT_TABLE_CHECK_H_

#include <array>
#include <cstdint>
#include <vector>
#include <nlohmann/json.hpp>
#include <string>

#include "checkout/plugin.h"

namespace checkout::runner {

/// Thresholds of the table check; RunnerConfig carries one (config keys under
/// runner.table_check). The table is the plane z = 0 of the robot base frame, the
/// same table model the grasp planner uses when the frame's camera pose is known.
struct TableCheckConfig {
  /// A point counts as "something on the table" this far above the plane (m): well
  /// above the depth noise (robot_sim's Kinect model: sigma about 2 mm at 0.8 m).
  double min_height_m = 0.008;
  /// Points higher than this are the robot itself or a person, not an item (m).
  double max_height_m = 0.60;
  /// Connected groups of raised pixels smaller than this are noise.
  int min_blob_px = 20;
  /// The workspace in the base frame: x and y ranges (m). It must cover every place
  /// the planner may grasp and an item may come to rest: robot_sim's table top is
  /// x 0.10-1.00, y -0.55-0.55, and the planner grasps anywhere on it. The former
  /// y -0.35-0.35 let two work-seed-2 cluttered checkouts end "completed" with an
  /// item left: one placed back at y = 0.40, one that slipped from the hand at the
  /// presentation point, then (0.40, -0.40) (issue 11, item 4).
  std::array<double, 2> workspace_x{0.15, 1.00};
  std::array<double, 2> workspace_y{-0.53, 0.53};
};

/// Sets the fields named in `j` (min_height_m, max_height_m, min_blob_px,
/// workspace_x, workspace_y = [low, high]).
/// @throws std::invalid_argument naming an unknown key or a malformed value.
void apply_json(const nlohmann::json& j, TableCheckConfig& c);
nlohmann::json to_json(const TableCheckConfig& c);

/// What the check saw.
struct TableCheck {
  /// false when the frame's camera pose is identity (unknown): the table plane
  /// cannot be placed, and clear/blobs say nothing.
  bool pose_known = false;
  bool clear = false;
  int blobs = 0;            ///< raised groups of at least min_blob_px pixels
  int raised_px = 0;        ///< pixels in those groups
  double max_height_m = 0;  ///< highest point among them
};

/// One raised group of pixels (something on the table), in the robot base frame.
struct TableBlob {
  std::vector<uint32_t> pixels;              ///< frame pixel indices (v * width + u)
  std::vector<std::array<float, 3>> points;  ///< the same pixels' points, base frame, m
  double top_m = 0;                          ///< highest point above the table
  /// Its points on the frame's outermost rows and columns: past them the item
  /// may go on out of view.
  std::vector<std::array<float, 3>> cut_points;
};

/// True when the pose is the identity (the SDK's "unknown").
bool camera_pose_unknown(const checkout_pose& p);

/// Looks for anything rising above the table inside the workspace.
/// @pre frame.xyz holds width * height points.
/// @throws std::invalid_argument when the config is inconsistent (a range whose
///   low end is not below its high end, min_height_m >= max_height_m, min_blob_px < 1).
/// When `blobs` is given it receives the groups counted in TableCheck::blobs.
TableCheck check_table(const checkout_depth_frame& frame, const TableCheckConfig& config,
                       std::vector<TableBlob>* blobs = nullptr);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_TABLE_CHECK_H_
