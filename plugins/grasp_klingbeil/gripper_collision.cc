#include "gripper_collision.h"

#include <algorithm>
#include <cmath>

namespace checkout::grasp_klingbeil {
namespace {

// Box spanning [x0, x1] x [y0, y1] x [z0, z1] in the gripper frame of `g`.
Box frame_box(const RobustGrasp& g, double x0, double x1, double y0, double y1, double z0,
              double z1) {
  Box b;
  b.rotation = g.rotation;
  b.half_extent = {0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * (z1 - z0)};
  b.centre =
      g.position + g.rotation * Eigen::Vector3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1));
  return b;
}

}  // namespace

std::array<Box, 3> gripper_boxes(const RobustGrasp& g, const PlannerConfig& c) {
  const double tip = c.tip_overshoot;
  const double palm_face = tip - c.max_grasp_depth;
  const double back = c.check_approach_path ? c.pregrasp_distance : 0.0;
  // The hand opens finger_clearance past each contact, at most to max_opening.
  const double inner = std::min(0.5 * g.spread + c.finger_clearance, 0.5 * c.max_opening);
  const double outer = inner + c.finger_thickness;
  const double hw = 0.5 * c.pad_width;
  return {frame_box(g, palm_face - back, tip, -outer, -inner, -hw, hw),
          frame_box(g, palm_face - back, tip, inner, outer, -hw, hw),
          frame_box(g, palm_face - c.palm_depth - back, palm_face, -0.5 * c.palm_width,
                    0.5 * c.palm_width, -0.5 * c.palm_height, 0.5 * c.palm_height)};
}

std::array<Box, 3> unseen_boxes(const RobustGrasp& g, const PlannerConfig& c) {
  std::array<Box, 3> boxes = gripper_boxes(g, c);
  const double cut = std::min(c.unseen_tip_allowance, 2 * boxes[0].half_extent.x());
  for (int f = 0; f < 2; ++f) {
    // The tip end lies along +approach (the boxes' x).
    boxes[f].half_extent.x() -= 0.5 * cut;
    boxes[f].centre -= 0.5 * cut * boxes[f].rotation.col(0);
  }
  return boxes;
}

std::array<int, 3> count_points_in_boxes(const std::array<Box, 3>& boxes, const SceneCloud& s) {
  std::array<int, 3> counts{0, 0, 0};
  for (size_t b = 0; b < boxes.size(); ++b) {
    const Box& box = boxes[b];
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    bool behind = false;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d d((corner & 1 ? 1 : -1) * box.half_extent.x(),
                              (corner & 2 ? 1 : -1) * box.half_extent.y(),
                              (corner & 4 ? 1 : -1) * box.half_extent.z());
      const Eigen::Vector3d p = box.centre + box.rotation * d;
      if (p.z() < 0.05) {
        behind = true;
        break;
      }
      const double u = s.intrinsics.fx * p.x() / p.z() + s.intrinsics.cx;
      const double v = s.intrinsics.fy * p.y() / p.z() + s.intrinsics.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    int u0 = 0, u1 = s.width - 1, v0 = 0, v1 = s.height - 1;
    if (!behind) {
      u0 = std::max(0, static_cast<int>(std::floor(umin)));
      u1 = std::min(s.width - 1, static_cast<int>(std::ceil(umax)));
      v0 = std::max(0, static_cast<int>(std::floor(vmin)));
      v1 = std::min(s.height - 1, static_cast<int>(std::ceil(vmax)));
    }
    const Eigen::Matrix3f rt = box.rotation.transpose().cast<float>();
    const Eigen::Vector3f centre = box.centre.cast<float>();
    const Eigen::Vector3f half = box.half_extent.cast<float>();
    int n = 0;
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const float* p = s.xyz + 3 * (static_cast<size_t>(v) * s.width + u);
        if (!(p[2] > 0)) continue;
        const Eigen::Vector3f d = rt * (Eigen::Vector3f(p[0], p[1], p[2]) - centre);
        if (std::abs(d.x()) <= half.x() && std::abs(d.y()) <= half.y() &&
            std::abs(d.z()) <= half.z())
          ++n;
      }
    }
    counts[b] = n;
  }
  return counts;
}

bool reaches_further_into_unseen(const std::array<int, 3>& before, const std::array<int, 3>& after,
                                 const PlannerConfig& c) {
  for (int b = 0; b < 3; ++b) {
    const int allowed = before[b] >= c.collision_min_points
                            ? static_cast<int>((1 + c.unseen_move_tolerance) * before[b])
                            : c.collision_min_points - 1;
    if (after[b] > allowed) return true;
  }
  return false;
}

}  // namespace checkout::grasp_klingbeil
