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

/// The blob with a point nearest to (x, y) on the table plane; -1 when there is none.
int nearest_blob(const std::vector<TableBlob>& blobs, double x, double y);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_TABLE_FOOTPRINT_H_
