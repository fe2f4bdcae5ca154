#ifndef CHECKOUT_ROBOT_SIM_RAY_CASTER_H_
#define CHECKOUT_ROBOT_SIM_RAY_CASTER_H_

#include <Eigen/Core>
#include <vector>

#include "world.h"

namespace checkout::robot_sim {

/// One solid the cameras see: a box, cylinder or capsule at a pose.
struct Primitive {
  Shape type = Shape::kBox;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  ///< box half extents; (radius, half-length, 0)
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d albedo{0.5, 0.5, 0.5};
  const Label* label = nullptr;  ///< printed barcode label, or none
  double bound = 0;              ///< bounding sphere radius about pos
  Part part = Part::kNone;
  int item = -1;
};

/// A ray's first intersection.
struct Hit {
  double t = 0;  ///< distance along the (unit) ray
  int prim = -1;
  Eigen::Vector3d local_point;  ///< in the primitive's frame
  Eigen::Vector3d normal;       ///< world frame, unit, facing the ray origin side
};

/// The solids of a World at its current state (parked items and the bag left out
/// unless asked). Table, items, palm, forearm and pads.
std::vector<Primitive> primitives_of(const World& world);

/// First hit of the ray o + t d (d unit) with t in (0, t_max) among `prims`, or false.
bool cast_ray(const std::vector<Primitive>& prims, const Eigen::Vector3d& o,
              const Eigen::Vector3d& d, double t_max, Hit* hit);

/// Single-primitive test used by cast_ray.
bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
               Hit* hit);

/// The terms of intersect() that depend on the ray's origin alone, computed once
/// for a camera's rays (the same numbers, so the same hits).
struct OriginTerms {
  Eigen::Vector3d oc;  ///< origin - p.pos
  Eigen::Vector3d lo;  ///< oc in the primitive's frame
  double c = 0;        ///< |oc|^2 - bound^2
};
OriginTerms origin_terms(const Primitive& p, const Eigen::Vector3d& o);
/// intersect() from the origin `f` was made for.
bool intersect(const Primitive& p, const OriginTerms& f, const Eigen::Vector3d& d, double t_max,
               Hit* hit);

/// Surface reflectance at a hit, RGB 0..1: the item colour, or the label's white
/// paper and black bars. `footprint` (metres per pixel on the surface) box-filters
/// the bars so thin modules grey out as a real lens would.
Eigen::Vector3d reflectance(const Primitive& p, const Hit& hit, double footprint);

/// True when the hit lies on a printed label (used to supersample only there).
bool on_label(const Primitive& p, const Hit& hit);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_RAY_CASTER_H_
