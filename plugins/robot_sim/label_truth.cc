#include "label_truth.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "catalogue.h"
#include "world.h"

namespace checkout::robot_sim {
namespace {

// The label's surface point at label coordinates (u along the bars' sequence,
// v along the bars), in the primitive's frame: the inverse of ray_caster.cc's
// label_uv for each kind of label.
Eigen::Vector3d label_point(const Primitive& p, double u, double v) {
  const Label& l = *p.label;
  if (!l.wrapped && p.type == Shape::kCylinder) return {u, v, l.sign * p.half.y()};
  if (!l.wrapped) {
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    const int a = (l.axis + 1) % 3, b = (l.axis + 2) % 3;
    const bool a_long = p.half[a] >= p.half[b];
    q[l.axis] = l.sign * p.half[l.axis];
    q[a_long ? a : b] = u;
    q[a_long ? b : a] = v;
    return q;
  }
  const double r = p.half.x();
  const double arc = l.ladder ? v : u, z = l.ladder ? u : v;
  return {r * std::cos(arc / r), r * std::sin(arc / r), z};
}

}  // namespace

LabelSight label_sight(const std::vector<Primitive>& prims, int item,
                       const Eigen::Isometry3d& camera, const Pinhole& k) {
  LabelSight out;
  int idx = -1;
  for (size_t i = 0; i < prims.size(); ++i)
    if (prims[i].item == item && prims[i].label) idx = static_cast<int>(i);
  if (idx < 0) return out;
  out.labelled = true;
  const Primitive& p = prims[static_cast<size_t>(idx)];
  const Label& l = *p.label;
  const Eigen::Vector3d eye = camera.translation();
  const Eigen::Isometry3d to_cam = camera.inverse();
  const double max_cos = std::cos(kMaxFacingDeg * M_PI / 180);
  auto world_of = [&](double u, double v) {
    return Eigen::Vector3d(p.pos + p.rot * label_point(p, u, v));
  };
  auto pixel_of = [&](const Eigen::Vector3d& w, Eigen::Vector2d* px) {
    const Eigen::Vector3d c = to_cam * w;
    if (c.z() <= 1e-6) return false;
    *px = {k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy};
    return px->x() >= 0 && px->y() >= 0 && px->x() < k.width && px->y() < k.height;
  };
  // Why a sample point is not seen (or kSeen): the first hit on the ray from the
  // eye must be this label's point, facing the camera within kMaxFacingDeg,
  // inside the frame.
  enum Cause { kSeen, kOutside, kGrazing, kPad, kPalm, kSelf, kOther, kCauses };
  auto look = [&](double u, double v, double* facing_cos) {
    const Eigen::Vector3d w = world_of(u, v);
    Eigen::Vector2d px;
    if (!pixel_of(w, &px)) return kOutside;
    const Eigen::Vector3d d = (w - eye).normalized();
    const double dist = (w - eye).norm();
    Hit hit;
    if (!cast_ray(prims, eye, d, dist + 0.002, &hit)) return kSelf;  // behind its own surface
    const Primitive& first = prims[static_cast<size_t>(hit.prim)];
    if (hit.prim != idx || (eye + hit.t * d - w).norm() > 0.001) {
      if (first.part == Part::kPadLeft || first.part == Part::kPadRight) return kPad;
      if (first.part == Part::kPalm) return kPalm;
      return first.item == item ? kSelf : kOther;
    }
    const double c = -hit.normal.dot(d);
    if (facing_cos) *facing_cos = c;
    return c >= max_cos ? kSeen : kGrazing;
  };
  const int n = static_cast<int>(l.modules.size());
  const double half_u = 0.5 * n * l.module_m, half_v = 0.5 * l.bar_height_m;
  constexpr int kColumns = 20;  // every ~5 modules of a 95-module symbol, both ends included
  double best_v = 0;
  std::array<int, kCauses> best_causes{};
  for (double fv : {0.0, -0.35, 0.35}) {
    std::array<int, kCauses> causes{};
    for (int c = 0; c < kColumns; ++c)
      ++causes[look(-half_u + 2 * half_u * c / (kColumns - 1), fv * 2 * half_v, nullptr)];
    if (static_cast<double>(causes[kSeen]) / kColumns > out.best_row || fv == 0.0) {
      out.best_row = static_cast<double>(causes[kSeen]) / kColumns;
      best_v = fv * 2 * half_v;
      best_causes = causes;
    }
  }
  static const char* const kNames[kCauses] = {"",     "outside the frame", "grazing",     "pad",
                                              "palm", "the item itself",   "another item"};
  int most = 0;
  for (int c = kOutside; c < kCauses; ++c)
    if (best_causes[c] > most) {
      most = best_causes[c];
      out.hidden_by = kNames[c];
    }
  // Facing and module size in the middle of the best row.
  double facing_cos = -1;  // stays -1 when that point is hidden
  look(0, best_v, &facing_cos);
  if (facing_cos > -1) {
    out.facing_deg = std::acos(std::clamp(facing_cos, -1.0, 1.0)) * 180 / M_PI;
    Eigen::Vector2d a, b;
    if (facing_cos >= max_cos && pixel_of(world_of(-0.5 * l.module_m, best_v), &a) &&
        pixel_of(world_of(0.5 * l.module_m, best_v), &b))
      out.px_per_module = (b - a).norm();
  }
  return out;
}

}  // namespace checkout::robot_sim
