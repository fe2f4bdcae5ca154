// How much of the table a frame shows covered, from the raised blobs of the table
// check: what the runner compares across frames to notice an item that left the
// table (issue 11 item 4) without knowing which items there are.
#ifndef CHECKOUT_SERVER_CHECKOUT_TABLE_FOOTPRINT_H_
#define CHECKOUT_SERVER_CHECKOUT_TABLE_FOOTPRINT_H_

#include <array>
#include <span>
#include <vector>

#include "checkout/table_check.h"

namespace checkout::runner {

/// Square cells of `cell_m` on the table plane (base frame x, y) under any point of
/// `blobs`: a seen item's footprint, unlike its pixel count, does not grow or shrink
/// with its distance from the camera.
/// @pre cell_m > 0.
int covered_cells(std::span<const TableBlob> blobs, double cell_m);

/// The volume under the frame's raised surface (m^3): per cell of `cell_m`, its
/// highest point times the cell's area. Unlike the footprint it barely changes
/// when an item is turned onto another face (a box stood on its end covers a fifth
/// of the table it did, under the same volume), so it tells an item that left from
/// one that was turned. The hollow under a lying cylinder or a leaning item counts
/// as full.
/// @pre cell_m > 0.
double covered_volume(std::span<const TableBlob> blobs, double cell_m);

/// The most cells of `cell_m` (covered_cells' count) that an item of these sides
/// (m, any order) can cover lying on its largest face at any yaw: the area of that
/// face grown by one cell, at the worst turn (45 deg), in cells.
/// @pre cell_m > 0.
double largest_face_cells(const std::array<double, 3>& sides_m, double cell_m);

/// Where on the table an item held between a parallel gripper's pads can have
/// lain: a disc about the grasp point (the pads' midpoint).
struct GraspReach {
  double x = 0, y = 0;  ///< the grasp point on the table (base frame, m)
  double radius_m = 0;
  /// True when the point (px, py) lies outside the disc.
  bool beyond(double px, double py) const;
};

/// The reach of an item of these pack sides (m, any order) held by grasp `g`: to
/// its farthest corner, half its second side across the pads and its whole
/// longest side along them (a grasp near one end; any other pair of sides reaches
/// less), plus `margin_m`. A disc, not the rectangle the closing axis would
/// draw: a long item grasped askew at one end (robot_sim: a soda bottle by its
/// neck, 33 deg off its axis) lies across the closing axis farther than its sides.
GraspReach pack_reach(const checkout_grasp& g, const std::array<double, 3>& sides_m,
                      double margin_m);

/// A covered cell (covered_cells' cells) and the highest point over it (m).
struct CellTop {
  int ix = 0, iy = 0;  ///< the cell [ix, ix + 1) x [iy, iy + 1) cell_m
  float top = 0;
};

/// The covered cells of `blobs` with their highest points, sorted by (ix, iy).
/// @pre cell_m > 0.
std::vector<CellTop> cell_tops(std::span<const TableBlob> blobs, double cell_m);

/// What changed from one frame's cells to the next's, beyond a grasp's reach.
struct FarChange {
  double gone_m2 = 0;    ///< covered before, not now, with its centre beyond the reach
  double lost_m3 = 0;    ///< height lost over cells beyond the reach, times their area
  double new_m2 = 0;     ///< covered now, not before, anywhere
  double gained_m3 = 0;  ///< height gained over any cell, times its area
};

/// Compares `before` and `now` (cell_tops of two frames): what the table lost
/// beyond `reach`, and what it gained anywhere. An item taken from inside the
/// reach can take only what lies in it; a neighbour that shifted leaves cells
/// (lost) and covers others (gained); one that left only leaves.
/// @pre cell_m > 0, both sorted as cell_tops returns them.
FarChange far_change(const std::vector<CellTop>& before, const std::vector<CellTop>& now,
                     const GraspReach& reach, double cell_m);

/// The blob with a point nearest to (x, y) on the table plane; -1 when there is none.
int nearest_blob(const std::vector<TableBlob>& blobs, double x, double y);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_TABLE_FOOTPRINT_H_
