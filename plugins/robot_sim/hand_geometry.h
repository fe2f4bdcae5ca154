// The simulated hand's geometry that its motions share (sim_robot*.cc): where a
// hand pose puts the palm and pads, and a rotation built from two axes.
#ifndef CHECKOUT_ROBOT_SIM_HAND_GEOMETRY_H_
#define CHECKOUT_ROBOT_SIM_HAND_GEOMETRY_H_

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "world.h"

namespace checkout::robot_sim {

/// The rotation whose x axis is along `x` and whose y axis is `y` made
/// orthogonal to it. @pre x and y are not parallel.
inline Eigen::Matrix3d frame(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  Eigen::Matrix3d r;
  r.col(0) = x.normalized();
  r.col(1) = (y - y.dot(r.col(0)) * r.col(0)).normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  return r;
}

/// Lowest point (base frame z) of palm and pads for a hand pose and finger gap.
inline double lowest_z(const Eigen::Isometry3d& hand, double gap) {
  using namespace layout;
  double z = 1e9;
  for (double x : {-0.03, 0.0, kPadLength})
    for (double y : {-(gap / 2 + kPadThickness), gap / 2 + kPadThickness, -0.062, 0.062})
      for (double zz : {-kPadWidth / 2, kPadWidth / 2}) {
        if (x > 0 && std::abs(y) > gap / 2 + kPadThickness + 1e-9) continue;
        z = std::min(z, (hand * Eigen::Vector3d(x, y, zz)).z());
      }
  return z;
}

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_HAND_GEOMETRY_H_
