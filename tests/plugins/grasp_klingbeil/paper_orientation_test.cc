#include "paper_orientation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace checkout::grasp_klingbeil {
namespace {

// Contacts of a pair on a plane with normal n: chord along c, pair offset along w.
struct Pair {
  Eigen::Vector3d mu_i, mu_j, eta_i, eta_j;
};
Pair pair_on_plane(const Eigen::Vector3d& centre, const Eigen::Vector3d& chord,
                   const Eigen::Vector3d& along) {
  return {centre - 0.03 * chord - 0.0125 * along, centre + 0.03 * chord - 0.0125 * along,
          centre - 0.03 * chord + 0.0125 * along, centre + 0.03 * chord + 0.0125 * along};
}

TEST(PaperOrientation, ApproachIsTheContactPlaneNormalIntoTheScene) {
  // A plane tilted 40 deg about the camera's x axis: not the optical axis.
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d chord = tilt * Eigen::Vector3d::UnitX(),
                        along = tilt * Eigen::Vector3d::UnitY();
  const Pair p = pair_on_plane({0.1, 0.0, 0.9}, chord, along);
  const Eigen::Matrix3d r = contact_plane_orientation(p.mu_i, p.mu_j, p.eta_i, p.eta_j);
  const Eigen::Vector3d n = tilt * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(r.col(0).dot(n), 1.0, 1e-9);                // x = u, signed into the scene (n.z > 0)
  EXPECT_NEAR(r.col(1).dot(chord), 1.0, 1e-9);            // closing from the i to the j contacts
  EXPECT_NEAR(std::abs(r.col(2).dot(along)), 1.0, 1e-9);  // pads along v
  EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
}

TEST(PaperOrientation, NormalFacingTheCameraIsFlippedIntoTheScene) {
  // Same plane, contacts listed so that chord x v points at the camera.
  const Pair p = pair_on_plane({0, 0, 1}, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX());
  const Eigen::Matrix3d r = contact_plane_orientation(p.mu_i, p.mu_j, p.eta_i, p.eta_j);
  EXPECT_NEAR(r.col(0).z(), 1.0, 1e-9);
  EXPECT_NEAR(r.col(1).y(), 1.0, 1e-9);
}

TEST(PaperOrientation, HiddenEdgeContactTiltsTheApproach) {
  // One contact on the visible front face, the other 3 cm deeper on a hidden edge:
  // u leans away from the optical axis, as on the PR2's oblique frames.
  const Eigen::Vector3d a(0, 0, 1.0), b(0.06, 0, 1.03);
  const Eigen::Vector3d w(0, 0.025, 0);
  const Eigen::Matrix3d r = contact_plane_orientation(a, b, a + w, b + w);
  const double tilt_deg = std::acos(r.col(0).z()) * 180 / 3.14159265358979;
  EXPECT_NEAR(tilt_deg, std::atan2(0.03, 0.06) * 180 / 3.14159265358979, 1e-6);
}

TEST(PaperOrientation, CollinearContactsFallBackToAValidRotation) {
  const Eigen::Vector3d a(0, 0, 1), b(0.05, 0, 1);
  const Eigen::Matrix3d r = contact_plane_orientation(a, b, a, b);
  EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  EXPECT_NEAR(r.col(1).x(), 1.0, 1e-9);
  EXPECT_GE(r.col(0).z(), 0.0);
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
