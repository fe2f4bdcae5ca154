// Torsional and rolling friction of a rubber gripper pad on an item, from contact
// mechanics (Hertz; Johnson, Contact Mechanics, 1985, ch. 4-5; Tabor 1955 for rolling
// hysteresis). MuJoCo's condim 6 contact resists a spin about the contact normal up
// to spin * f_n and a roll up to roll * f_n (both lengths, metres), so the friction
// parameters of an item geom are these lengths. README "Calibrated contact" shows
// the numbers.
#ifndef CHECKOUT_ROBOT_SIM_CONTACT_MODEL_H_
#define CHECKOUT_ROBOT_SIM_CONTACT_MODEL_H_

#include "catalogue.h"

namespace checkout::robot_sim::contact {

/// Rubber pad: E = 5 MPa, Poisson 0.5 (a nitrile/neoprene pad); items are rigid
/// beside it, so E* = E / (1 - nu^2).
inline constexpr double kPadModulus = 5e6;
inline constexpr double kPadPoisson = 0.5;
/// Rubber's hysteresis loss fraction in rolling (Tabor's alpha), 0.1-0.3: take 0.2.
inline constexpr double kHysteresis = 0.2;
/// The squeeze the estimates assume: the default finger force limit.
inline constexpr double kGripForce = 40.0;
/// Pad patch on a flat face: pad width across, grasp depth along the approach (the
/// planner's desired grasp depths are 25-32 mm).
inline constexpr double kFlatPatchDepth = 0.030;

double effective_modulus();

/// Half-width b of the Hertz line contact of a cylinder of radius r pressed with
/// force f over length l onto the pad: b = sqrt(4 f r / (pi l E*)).
double line_half_width(double f, double r, double l);
/// Radius a of the Hertz circle of a sphere of radius r pressed with f: (3 f r / 4 E*)^(1/3).
double point_radius(double f, double r);

/// Spin resistance length = M_max / f_n for a coefficient mu:
/// flat a x b patch, uniform pressure: mu * mean distance from the patch centre;
double flat_patch_spin(double mu, double a, double b);
/// line contact of length l (uniform along it; its width adds < 1 %): mu * l / 4;
double line_spin(double mu, double l);
/// Hertz circle of radius a: mu * 3 pi a / 16.
double point_spin(double mu, double a);

/// Rolling resistance length = M_roll / f_n from hysteresis (Tabor): line contact
/// 2 alpha b / (3 pi), point contact 3 alpha a / 16. A flat patch resists rocking by
/// its extent, which MuJoCo's multi-point box contacts already model: 0.
double line_roll(double b);
double point_roll(double a);

/// What a pad holds on one solid part: spin and roll lengths (metres) at `mu`.
struct PartContact {
  double spin = 0, roll = 0;
  const char* model = "";  ///< "flat patch", "line", "point"
};
/// Box: flat patch of min(pad width, middle extent) x min(kFlatPatchDepth, largest
/// extent); cylinder and capsule: a line contact along the pad width (a lying item
/// grasped across, the case that decides whether a held bottle pivots), b from Hertz.
PartContact part_contact(const ItemPart& part, double mu);

}  // namespace checkout::robot_sim::contact

#endif  // CHECKOUT_ROBOT_SIM_CONTACT_MODEL_H_
