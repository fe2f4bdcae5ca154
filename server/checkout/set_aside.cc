#include "checkout/set_aside.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace checkout::runner {

double set_aside_radius(const FacePair& f, double same_item_radius_m) {
  if (f.length_m <= 0) return same_item_radius_m;
  // A grasp at end_share e of the half-length off the middle has the far end
  // (1 + e) half-lengths away.
  const double reach = 0.5 * f.length_m * (1.0 + std::clamp(f.end_share, 0.0, 1.0));
  return std::max(same_item_radius_m, reach + 0.02);
}

void SetAside::add(SetAsideItem item) {
  if (!(item.radius_m > 0)) throw std::invalid_argument("set aside: radius_m must be > 0");
  items_.push_back(std::move(item));
}

bool SetAside::covers(double x, double y) const {
  for (const SetAsideItem& s : items_)
    if (std::hypot(x - s.x, y - s.y) <= s.radius_m) return true;
  return false;
}

std::string SetAside::summary() const {
  std::string out = std::to_string(items_.size()) + (items_.size() == 1 ? " item" : " items") +
                    " set aside on the table for a person to scan: ";
  for (size_t i = 0; i < items_.size(); ++i) {
    char at[96];
    std::snprintf(at, sizeof at, " (last grasped at x %.2f m, y %.2f m)", items_[i].x, items_[i].y);
    out += (i ? "; " : "") + items_[i].why + at;
  }
  return out;
}

nlohmann::json to_json(const SetAsideItem& s) {
  return {{"spot_m", {s.x, s.y}}, {"radius_m", s.radius_m}, {"kind", s.kind}, {"why", s.why}};
}

}  // namespace checkout::runner
