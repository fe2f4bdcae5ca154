#include "contact_model.h"

#include <algorithm>
#include <cmath>

#include "world.h"

namespace checkout::robot_sim::contact {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double effective_modulus() { return kPadModulus / (1 - kPadPoisson * kPadPoisson); }

double line_half_width(double f, double r, double l) {
  return std::sqrt(4 * f * r / (kPi * l * effective_modulus()));
}

double point_radius(double f, double r) { return std::cbrt(3 * f * r / (4 * effective_modulus())); }

double flat_patch_spin(double mu, double a, double b) {
  // Mean distance of a uniform a x b rectangle from its centre, by a midpoint sum
  // (the closed form is long; 200 x 200 cells are exact to 1e-5).
  constexpr int n = 200;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      sum += std::hypot((i + 0.5) / n - 0.5, (j + 0.5) / n * b / a - 0.5 * b / a);
  return mu * a * sum / (n * n);
}

double line_spin(double mu, double l) { return mu * l / 4; }

double point_spin(double mu, double a) { return mu * 3 * kPi * a / 16; }

double line_roll(double b) { return 2 * kHysteresis * b / (3 * kPi); }

double point_roll(double a) { return 3 * kHysteresis * a / 16; }

PartContact part_contact(const ItemPart& p, double mu) {
  using layout::kPadWidth;
  PartContact c;
  if (p.shape == Shape::kBox) {
    std::array<double, 3> e{2 * p.half[0], 2 * p.half[1], 2 * p.half[2]};
    std::sort(e.begin(), e.end());
    c.spin = flat_patch_spin(mu, std::min(kPadWidth, e[1]), std::min(kFlatPatchDepth, e[2]));
    c.model = "flat patch";
    return c;
  }
  const double cyl = 2 * p.half[1];  // length of the straight part
  if (p.shape == Shape::kCapsule && cyl < 0.005) {
    const double a = point_radius(kGripForce, p.half[0]);
    c.spin = point_spin(mu, a);
    c.roll = point_roll(a);
    c.model = "point";
    return c;
  }
  const double len = std::min(kPadWidth, cyl);
  const double b = line_half_width(kGripForce, p.half[0], len);
  c.spin = line_spin(mu, len);
  c.roll = line_roll(b);
  c.model = "line";
  return c;
}

}  // namespace checkout::robot_sim::contact
