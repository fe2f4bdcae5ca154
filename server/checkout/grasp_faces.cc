#include "checkout/grasp_faces.h"

#include <cmath>

namespace checkout::runner {

FacePair face_pair_of(const checkout_grasp& g, const checkout_depth_frame& frame,
                      const std::vector<TableBlob>& blobs, double radius_m) {
  FacePair f;
  f.width_m = g.spread;
  const double mu = (g.contact_px[0][0] + g.contact_px[1][0]) / 2;
  const double mv = (g.contact_px[0][1] + g.contact_px[1][1]) / 2;
  // The blob pixel nearest the contact midpoint, within 3 px.
  const TableBlob* blob = nullptr;
  size_t at = 0;
  double best = 9.5;
  for (const TableBlob& b : blobs)
    for (size_t k = 0; k < b.pixels.size(); ++k) {
      const double du = double(b.pixels[k] % frame.width) - mu;
      const double dv = double(b.pixels[k] / frame.width) - mv;
      if (du * du + dv * dv < best) {
        best = du * du + dv * dv;
        blob = &b;
        at = k;
      }
    }
  if (blob == nullptr) return f;
  const auto& c = blob->points[at];
  // Horizontal covariance of the blob's points near the grasp.
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (const auto& p : blob->points) {
    const double x = p[0] - c[0], y = p[1] - c[1];
    if (x * x + y * y > radius_m * radius_m) continue;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    syy += y * y;
    sxy += x * y;
  }
  if (n < 3) return f;
  const double mx = sx / n, my = sy / n;
  const double cxx = sxx / n - mx * mx, cyy = syy / n - my * my, cxy = sxy / n - mx * my;
  const double half = (cxx + cyy) / 2, d = std::sqrt((cxx - cyy) * (cxx - cyy) / 4 + cxy * cxy);
  const double l1 = half + d, l2 = std::max(half - d, 0.0);
  if (l1 < 1.5 * 1.5 * l2) return f;  // lengths go as the square root of the variances
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  const double ax = std::cos(angle), ay = std::sin(angle);
  const double hx = g.closing[0], hy = g.closing[1], h = std::hypot(hx, hy);
  if (h < 0.5) return f;  // a closing axis mostly vertical: not a top-down pair
  f.axis = std::abs(ax * hx + ay * hy) / h > std::sqrt(0.5) ? FaceAxis::kAlong : FaceAxis::kAcross;
  return f;
}

bool same_face_pair(const FacePair& a, const FacePair& b, double tolerance_m) {
  if (std::abs(a.width_m - b.width_m) > tolerance_m) return false;
  return a.axis == FaceAxis::kUnknown || b.axis == FaceAxis::kUnknown || a.axis == b.axis;
}

nlohmann::json to_json(const FacePair& f) {
  return {{"width_m", f.width_m},
          {"axis", f.axis == FaceAxis::kAlong    ? "along"
                   : f.axis == FaceAxis::kAcross ? "across"
                                                 : "unknown"}};
}

void UnreadGrasps::add(const std::array<double, 2>& spot, const FacePair& pair) {
  tried_.push_back({spot, pair});
}

bool UnreadGrasps::is_near(const std::array<double, 2>& a, const std::array<double, 2>& b) const {
  return std::hypot(a[0] - b[0], a[1] - b[1]) <= radius_;
}

bool UnreadGrasps::tried(const std::array<double, 2>& spot, const FacePair& pair) const {
  for (const Tried& t : tried_)
    if (is_near(t.spot, spot) && same_face_pair(t.pair, pair, tolerance_)) return true;
  return false;
}

void UnreadGrasps::forget_near(const std::array<double, 2>& spot) {
  std::erase_if(tried_, [&](const Tried& t) { return is_near(t.spot, spot); });
}

nlohmann::json UnreadGrasps::near(const std::array<double, 2>& spot) const {
  nlohmann::json out = nlohmann::json::array();
  for (const Tried& t : tried_)
    if (is_near(t.spot, spot)) out.push_back(to_json(t.pair));
  return out;
}

std::array<double, 2> spot_of(const checkout_grasp& g) {
  return {g.pose.position[0], g.pose.position[1]};
}

int choose_grasp(const std::vector<checkout_grasp>& grasps, const std::vector<FacePair>& faces,
                 const std::vector<bool>& usable, const UnreadGrasps& unread) {
  int best = -1;
  for (size_t i = 0; i < grasps.size(); ++i) {
    if (!usable[i]) continue;
    if (best < 0) best = static_cast<int>(i);
    // An alternative the planner saw colliding is no better than the hidden label:
    // on work seed 2, 2 of 4 preferred grasps were not collision-free and collided.
    const bool clear = grasps[i].collision_free != 0 || grasps[best].collision_free == 0;
    if (clear && !unread.tried(spot_of(grasps[i]), faces[i])) return static_cast<int>(i);
  }
  return best;
}

}  // namespace checkout::runner
