#include "ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace checkout::robot_sim {
namespace {

constexpr double kNoHitYet = std::numeric_limits<double>::infinity();

bool box_hit(const Eigen::Vector3d& h, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
             double t_max, double* t_out, Eigen::Vector3d* n_out) {
  double t0 = 0, t1 = t_max;
  int axis = -1;
  double sign = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (std::abs(o[k]) > h[k]) return false;
      continue;
    }
    const double inv = 1.0 / d[k];
    double ta = (-h[k] - o[k]) * inv, tb = (h[k] - o[k]) * inv;
    double s = -1;
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = k;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // origin inside the box
  *t_out = t0;
  *n_out = Eigen::Vector3d::Zero();
  (*n_out)[axis] = sign;
  return true;
}

// Side of a z-axis cylinder of radius r limited to |z| <= hh.
bool side_hit(double r, double hh, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
              double* t_out, Eigen::Vector3d* n_out) {
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-14) return false;
  const double b = o.x() * d.x() + o.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= 1e-9 || t >= t_max) return false;
  const double z = o.z() + t * d.z();
  if (std::abs(z) > hh) return false;
  *t_out = t;
  *n_out = Eigen::Vector3d(o.x() + t * d.x(), o.y() + t * d.y(), 0) / r;
  return true;
}

bool sphere_hit(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o,
                const Eigen::Vector3d& d, double t_max, double* t_out, Eigen::Vector3d* n_out) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d), cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return false;
  const double t = -b - std::sqrt(disc);
  if (t <= 1e-9 || t >= t_max) return false;
  *t_out = t;
  *n_out = (oc + t * d) / r;
  return true;
}

}  // namespace

OriginTerms origin_terms(const Primitive& p, const Eigen::Vector3d& o) {
  OriginTerms f;
  f.oc = o - p.pos;
  f.lo = p.rot.transpose() * f.oc;
  f.c = f.oc.squaredNorm() - p.bound * p.bound;
  return f;
}

bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
               Hit* hit) {
  return intersect(p, origin_terms(p, o), d, t_max, hit);
}

bool intersect(const Primitive& p, const OriginTerms& f, const Eigen::Vector3d& d, double t_max,
               Hit* hit) {
  // Bounding sphere rejection first: most rays miss most solids.
  // With no hit yet (t_max infinite) the near root, finite, is never past it:
  // its square root is skipped, the outcome the same.
  const double b = f.oc.dot(d);
  const double disc = b * b - f.c;
  if (disc < 0 || (t_max < kNoHitYet && -b - std::sqrt(disc) >= t_max)) return false;
  const Eigen::Vector3d& lo = f.lo;
  const Eigen::Vector3d ld = p.rot.transpose() * d;
  double t = t_max;
  Eigen::Vector3d n;
  bool found = false;
  if (p.type == Shape::kBox) {
    found = box_hit(p.half, lo, ld, t_max, &t, &n);
  } else {
    const double r = p.half.x(), hh = p.half.y();
    double ts;
    Eigen::Vector3d ns;
    if (side_hit(r, hh, lo, ld, t, &ts, &ns)) {
      t = ts;
      n = ns;
      found = true;
    }
    if (p.type == Shape::kCylinder) {
      for (double s : {-1.0, 1.0}) {
        if (std::abs(ld.z()) < 1e-12) break;
        const double tc = (s * hh - lo.z()) / ld.z();
        if (tc <= 1e-9 || tc >= t) continue;
        const double x = lo.x() + tc * ld.x(), y = lo.y() + tc * ld.y();
        if (x * x + y * y > r * r) continue;
        t = tc;
        n = Eigen::Vector3d(0, 0, s);
        found = true;
      }
    } else {
      for (double s : {-1.0, 1.0}) {
        if (sphere_hit(Eigen::Vector3d(0, 0, s * hh), r, lo, ld, t, &ts, &ns) &&
            s * (lo.z() + ts * ld.z()) >= hh) {
          t = ts;
          n = ns;
          found = true;
        }
      }
    }
  }
  if (!found || t <= 1e-9 || t >= t_max) return false;
  hit->t = t;
  hit->local_point = lo + t * ld;
  hit->normal = p.rot * n;
  return true;
}

bool cast_ray(const std::vector<Primitive>& prims, const Eigen::Vector3d& o,
              const Eigen::Vector3d& d, double t_max, Hit* hit) {
  bool any = false;
  Hit h;
  for (size_t i = 0; i < prims.size(); ++i) {
    if (intersect(prims[i], o, d, t_max, &h)) {
      t_max = h.t;
      *hit = h;
      hit->prim = static_cast<int>(i);
      any = true;
    }
  }
  return any;
}

namespace {

// Label coordinates (u along the bars' sequence, v along the bars) of a hit, or false.
bool label_uv(const Primitive& p, const Hit& hit, double* u, double* v) {
  const Label& l = *p.label;
  const Eigen::Vector3d& q = hit.local_point;
  if (!l.wrapped && p.type == Shape::kCylinder) {
    // A flat label on an end disc (z = +-half-length), bars along the local y.
    if (std::abs(q.z() - l.sign * p.half.y()) > 1e-6) return false;
    *u = q.x();
    *v = q.y();
    return true;
  }
  if (!l.wrapped) {
    if (std::abs(q[l.axis] - l.sign * p.half[l.axis]) > 1e-6) return false;
    const int a = (l.axis + 1) % 3, b = (l.axis + 2) % 3;
    const bool a_long = p.half[a] >= p.half[b];
    *u = a_long ? q[a] : q[b];
    *v = a_long ? q[b] : q[a];
    return true;
  }
  if (std::abs(q.z()) > p.half.y() + 1e-9) return false;
  const double rr = std::hypot(q.x(), q.y());
  if (std::abs(rr - p.half.x()) > 1e-6) return false;
  const double arc = p.half.x() * std::atan2(q.y(), q.x());
  // Picket fence: the symbol runs round the side; ladder: along the axis.
  *u = l.ladder ? q.z() : arc;
  *v = l.ladder ? arc : q.z();
  return true;
}

}  // namespace

bool on_label(const Primitive& p, const Hit& hit) {
  if (!p.label) return false;
  double u, v;
  if (!label_uv(p, hit, &u, &v)) return false;
  const Label& l = *p.label;
  return std::abs(u) <= 0.5 * 113 * l.module_m && std::abs(v) <= 0.5 * l.bar_height_m + 0.002;
}

Eigen::Vector3d reflectance(const Primitive& p, const Hit& hit, double footprint) {
  if (!p.label) return p.albedo;
  double u, v;
  if (!label_uv(p, hit, &u, &v)) return p.albedo;
  const Label& l = *p.label;
  const int n = static_cast<int>(l.modules.size());
  // White label: the symbol plus 11/7-module quiet zones, and 2 mm above and below.
  if (std::abs(u) > 0.5 * (n + 18) * l.module_m || std::abs(v) > 0.5 * l.bar_height_m + 0.002)
    return p.albedo;
  const Eigen::Vector3d paper(0.92, 0.92, 0.9), ink(0.06, 0.06, 0.07);
  if (std::abs(v) > 0.5 * l.bar_height_m) return paper;
  // Box-filter the bar pattern over the pixel footprint: fraction of dark modules.
  const double half_w = std::max(0.5 * footprint, 1e-6);
  const double x0 = (u - half_w) / l.module_m + 0.5 * n, x1 = (u + half_w) / l.module_m + 0.5 * n;
  double dark = 0;
  for (int k = std::max(0, static_cast<int>(std::floor(x0)));
       k < std::min(n, static_cast<int>(std::ceil(x1))); ++k) {
    if (!l.modules[k]) continue;
    dark += std::min<double>(k + 1, x1) - std::max<double>(k, x0);
  }
  const double f = std::clamp(dark / (x1 - x0), 0.0, 1.0);
  return paper * (1 - f) + ink * f;
}

std::vector<Primitive> primitives_of(const World& world) {
  std::vector<Primitive> out;
  const mjModel* m = world.model();
  const mjData* d = world.data();
  for (int g = 0; g < m->ngeom; ++g) {
    int item = -1;
    const Part part = world.part_of_geom(g, &item);
    if (part == Part::kNone || part == Part::kBag || part == Part::kTable) continue;
    if (part == Part::kItem && world.parked(item)) continue;
    Primitive p;
    p.part = part;
    p.item = item;
    const int type = m->geom_type[g];
    p.type = type == mjGEOM_BOX        ? Shape::kBox
             : type == mjGEOM_CYLINDER ? Shape::kCylinder
                                       : Shape::kCapsule;
    if (type != mjGEOM_BOX && type != mjGEOM_CYLINDER && type != mjGEOM_CAPSULE) continue;
    p.half = Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
    if (p.type != Shape::kBox) p.half.z() = 0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p.rot(r, c) = d->geom_xmat[9 * g + 3 * r + c];
    p.pos = Eigen::Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    p.albedo =
        Eigen::Vector3d(m->geom_rgba[4 * g], m->geom_rgba[4 * g + 1], m->geom_rgba[4 * g + 2]);
    p.bound = p.type == Shape::kBox        ? p.half.norm()
              : p.type == Shape::kCylinder ? std::hypot(p.half.x(), p.half.y())
                                           : p.half.x() + p.half.y();
    p.bound += 1e-6;
    if (part == Part::kItem && world.part_index(g) == world.item(item).label_part)
      p.label = &world.item(item).label;
    out.push_back(p);
  }
  return out;
}

}  // namespace checkout::robot_sim
