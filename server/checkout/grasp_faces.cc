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
  // The outline's extent along the axis through the grasp: a strip as wide as the
  // outline (a uniform width W has variance W^2 / 12), out to the first empty 4 mm bin
  // on each side, so that an item beyond a gap in the same blob is not counted.
  const double strip = std::sqrt(3 * l2) + 0.005, bin = 0.004;
  constexpr int kBins = 40;  // 16 cm each way: longer than any item the hand holds
  bool filled[2][kBins] = {};
  for (const auto& p : blob->points) {
    const double x = p[0] - c[0], y = p[1] - c[1];
    if (std::abs(-ay * x + ax * y) > strip) continue;
    const double t = ax * x + ay * y;
    const int k = static_cast<int>(std::abs(t) / bin);
    if (k < kBins) filled[t < 0 ? 0 : 1][k] = true;
  }
  double reach[2] = {0, 0};
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < kBins && filled[side][k]; ++k) reach[side] = (k + 1) * bin;
  f.length_m = reach[0] + reach[1];
  if (f.length_m > 0) f.end_share = std::abs(reach[1] - reach[0]) / f.length_m;
  return f;
}

namespace {
bool near_an_end(const FacePair& f) {
  return f.axis == FaceAxis::kAcross && f.length_m >= 0.09 && f.end_share >= 0.6;
}
}  // namespace

bool suits_an_end_regrasp(const FacePair& f, const FacePair& last_tried, double weight_n) {
  constexpr double kMaxWidthM = 0.032, kMaxTorqueNm = 0.07;
  return near_an_end(f) && !near_an_end(last_tried) && f.width_m <= kMaxWidthM && weight_n > 0 &&
         weight_n * f.end_share * f.length_m / 2 <= kMaxTorqueNm;
}

bool same_face_pair(const FacePair& a, const FacePair& b, double tolerance_m) {
  if (std::abs(a.width_m - b.width_m) > tolerance_m) return false;
  return a.axis == FaceAxis::kUnknown || b.axis == FaceAxis::kUnknown || a.axis == b.axis;
}

nlohmann::json to_json(const FacePair& f) {
  return {{"width_m", f.width_m},
          {"length_m", f.length_m},
          {"end_share", f.end_share},
          {"axis", f.axis == FaceAxis::kAlong    ? "along"
                   : f.axis == FaceAxis::kAcross ? "across"
                                                 : "unknown"}};
}

}  // namespace checkout::runner
