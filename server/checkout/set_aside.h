// Items the runner gave up on and left on the table for a person, so that the
// checkout goes on with the others: a pharmacy would rather the robot bag the six
// items it can and hand over the one it cannot read than stop at the first.
#ifndef CHECKOUT_SERVER_CHECKOUT_SET_ASIDE_H_
#define CHECKOUT_SERVER_CHECKOUT_SET_ASIDE_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "checkout/grasp_faces.h"

namespace checkout::runner {

/// One item left on the table: where its last grasp was (base frame, m), how far
/// from there a grasp is taken to be on it, and why it was given up.
struct SetAsideItem {
  double x = 0, y = 0;
  double radius_m = 0;
  std::string kind;  ///< the failure kind of its last trouble (barcode_not_found, slipped, ...)
  std::string why;   ///< the bound it used up, as a person reads it
};

/// The radius around a grasp spot that still covers the item grasped there: the
/// runner knows an item only by where it grasped it, and a later grasp on the same
/// item may lie anywhere along its outline. At least `same_item_radius_m`; with a
/// long axis, the outline's reach from the grasp (its half-length, plus the share
/// it lay off the middle) and 2 cm for the place-back's turn.
/// @pre same_item_radius_m >= 0.
double set_aside_radius(const FacePair& f, double same_item_radius_m);

/// The items set aside in one checkout, until a person sees to the table.
class SetAside {
 public:
  /// @throws std::invalid_argument when `item.radius_m` is not positive.
  void add(SetAsideItem item);
  /// Whether a grasp at (x, y) lies on an item set aside (within its radius).
  bool covers(double x, double y) const;
  bool empty() const { return items_.empty(); }
  int size() const { return static_cast<int>(items_.size()); }
  const std::vector<SetAsideItem>& items() const { return items_; }
  /// A person saw to the table.
  void clear() { items_.clear(); }
  /// What a person is told: "2 items set aside on the table for a person to scan:
  /// no barcode read after 2 regrasps (last grasped at x 0.62 m, y -0.14 m); ...".
  /// @pre !empty().
  std::string summary() const;

 private:
  std::vector<SetAsideItem> items_;
};

nlohmann::json to_json(const SetAsideItem& s);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_SET_ASIDE_H_
