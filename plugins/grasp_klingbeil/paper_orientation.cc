#include "paper_orientation.h"

#include <cassert>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace checkout::grasp_klingbeil {

Eigen::Matrix3d contact_plane_orientation(const Eigen::Vector3d& mu_i, const Eigen::Vector3d& mu_j,
                                          const Eigen::Vector3d& eta_i,
                                          const Eigen::Vector3d& eta_j) {
  assert(mu_i.allFinite() && mu_j.allFinite() && eta_i.allFinite() && eta_j.allFinite());
  const Eigen::Vector3d pts[4] = {mu_i, mu_j, eta_i, eta_j};
  const Eigen::Vector3d mean = 0.25 * (mu_i + mu_j + eta_i + eta_j);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Eigen::Vector3d chord = 0.5 * ((mu_j - mu_i) + (eta_j - eta_i));
  const Eigen::Vector3d v = 0.5 * (eta_i + eta_j) - 0.5 * (mu_i + mu_j);

  // Least-squares plane: the eigenvector of the smallest eigenvalue. It is defined
  // only when the points spread in two directions (second eigenvalue well above it).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d u;
  if (es.eigenvalues()(1) > 1e-6 * std::max(es.eigenvalues()(2), 1e-18) &&
      es.eigenvalues()(1) > 1e-14) {
    u = es.eigenvectors().col(0);
  } else {
    u = chord.cross(v);
    if (u.norm() < 1e-12) u = Eigen::Vector3d::UnitZ();
  }
  u.normalize();
  if (u.z() < 0) u = -u;

  Eigen::Vector3d z = v - v.dot(u) * u;
  if (z.norm() < 1e-12) z = u.unitOrthogonal();
  z.normalize();
  Eigen::Vector3d y = z.cross(u);
  if (y.dot(chord) < 0) {
    y = -y;
    z = -z;
  }
  Eigen::Matrix3d r;
  r.col(0) = u;
  r.col(1) = y;
  r.col(2) = u.cross(y);
  return r;
}

}  // namespace checkout::grasp_klingbeil
