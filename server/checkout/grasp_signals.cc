#include "checkout/grasp_signals.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace checkout::runner {
namespace {

bool has(const checkout_gripper_signals& s, uint32_t bit) { return (s.measured & bit) != 0; }

std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", m * 1000);
  return b;
}

std::string newtons(double n) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f N", n);
  return b;
}

}  // namespace

void apply_json(const nlohmann::json& j, GraspSignalConfig& c) {
  if (!j.is_object()) throw std::invalid_argument("expected an object");
  for (const auto& [k, v] : j.items()) {
    double* f = k == "closed_opening_m"          ? &c.closed_opening_m
                : k == "min_pad_force_n"         ? &c.min_pad_force_n
                : k == "two_items_extra_m"       ? &c.two_items_extra_m
                : k == "slip_opening_drop_m"     ? &c.slip_opening_drop_m
                : k == "slip_effort_fraction"    ? &c.slip_effort_fraction
                : k == "collision_wrist_force_n" ? &c.collision_wrist_force_n
                : k == "hold_safety"             ? &c.hold_safety
                : k == "hold_friction"           ? &c.hold_friction
                : k == "hold_min_n"              ? &c.hold_min_n
                : k == "squeeze_pad_fraction"    ? &c.squeeze_pad_fraction
                                                 : nullptr;
    if (!f) throw std::invalid_argument(k + ": unknown field");
    if (!v.is_number()) throw std::invalid_argument(k + ": expected a number");
    const double x = v.get<double>();
    if (!(x >= 0) || ((f == &c.slip_effort_fraction || f == &c.squeeze_pad_fraction) && x > 1) ||
        (f == &c.hold_friction && !(x > 0 && x <= 2)))
      throw std::invalid_argument(k + ": out of range");
    *f = x;
  }
}

nlohmann::json to_json(const GraspSignalConfig& c) {
  return {{"closed_opening_m", c.closed_opening_m},
          {"min_pad_force_n", c.min_pad_force_n},
          {"two_items_extra_m", c.two_items_extra_m},
          {"slip_opening_drop_m", c.slip_opening_drop_m},
          {"slip_effort_fraction", c.slip_effort_fraction},
          {"collision_wrist_force_n", c.collision_wrist_force_n},
          {"hold_safety", c.hold_safety},
          {"hold_friction", c.hold_friction},
          {"hold_min_n", c.hold_min_n},
          {"squeeze_pad_fraction", c.squeeze_pad_fraction}};
}

double hold_force_n(const checkout_gripper_signals& lifted, const GraspSignalConfig& c) {
  if (!has(lifted, CHECKOUT_SIGNAL_WRIST) || c.hold_safety <= 0) return 0;
  const double weight = std::max(0.0, -lifted.wrist_force_n[2]);
  return std::max(c.hold_min_n, c.hold_safety * weight / (2 * c.hold_friction));
}

double squeezed_hold_force_n(const checkout_gripper_signals& lifted, const GraspSignalConfig& c) {
  GraspSignalConfig gentle = c;
  if (gentle.hold_safety <= 0) gentle.hold_safety = 2;
  return hold_force_n(lifted, gentle);
}

bool squeezed_out(const checkout_gripper_signals& s, const GraspSignalConfig& c) {
  if (!has(s, CHECKOUT_SIGNAL_PADS) || !has(s, CHECKOUT_SIGNAL_EFFORT) || s.effort_n <= 0)
    return false;
  return (s.pad_force_n[0] + s.pad_force_n[1]) / 2 < c.squeeze_pad_fraction * s.effort_n;
}

bool can_judge(const checkout_gripper_signals& s) {
  return has(s, CHECKOUT_SIGNAL_OPENING) || has(s, CHECKOUT_SIGNAL_PADS);
}

bool something_in_hand(const checkout_gripper_signals& s, const GraspSignalConfig& c) {
  if (has(s, CHECKOUT_SIGNAL_PADS))
    return std::max(s.pad_force_n[0], s.pad_force_n[1]) >= c.min_pad_force_n;
  return has(s, CHECKOUT_SIGNAL_OPENING) && s.opening_m > c.closed_opening_m;
}

GraspVerdict judge_closed(const checkout_gripper_signals& s, double planned_spread_m,
                          const GraspSignalConfig& c) {
  if (s.motion_fault)
    return {CHECKOUT_GRASP_COLLISION, std::string("the driver stopped: ") + s.motion_fault_message};
  if (has(s, CHECKOUT_SIGNAL_WRIST) && s.wrist_force_max_n > c.collision_wrist_force_n)
    return {CHECKOUT_GRASP_COLLISION, "wrist force " + newtons(s.wrist_force_max_n) +
                                          " on approach (limit " +
                                          newtons(c.collision_wrist_force_n) + ")"};
  if (has(s, CHECKOUT_SIGNAL_OPENING) && s.opening_m <= c.closed_opening_m)
    return {CHECKOUT_GRASP_MISSED, "fingers closed on nothing (opening " + mm(s.opening_m) + ")"};
  if (has(s, CHECKOUT_SIGNAL_PADS)) {
    const bool left = s.pad_force_n[0] >= c.min_pad_force_n,
               right = s.pad_force_n[1] >= c.min_pad_force_n;
    if (!left && !right)
      return {CHECKOUT_GRASP_MISSED, "neither pad is pressed (opening " + mm(s.opening_m) + ")"};
    if (!left || !right)
      return {CHECKOUT_GRASP_MISSED,
              std::string("only pad ") + (left ? "0" : "1") + " is pressed (" +
                  newtons(std::max(s.pad_force_n[0], s.pad_force_n[1])) + ")"};
  }
  if (has(s, CHECKOUT_SIGNAL_OPENING) && s.opening_m > planned_spread_m + c.two_items_extra_m)
    return {CHECKOUT_GRASP_TWO_ITEMS, "fingers stopped at " + mm(s.opening_m) + ", " +
                                          mm(s.opening_m - planned_spread_m) +
                                          " wider than the planned spread " + mm(planned_spread_m)};
  return {CHECKOUT_GRASP_HELD,
          "closed at " + mm(s.opening_m) + " (planned " + mm(planned_spread_m) + ")"};
}

GraspVerdict judge_holding(const checkout_gripper_signals& s,
                           const checkout_gripper_signals& closed, const GraspSignalConfig& c) {
  if (has(s, CHECKOUT_SIGNAL_OPENING) && s.opening_min_m <= c.closed_opening_m)
    return {CHECKOUT_GRASP_SLIPPED,
            "fingers reached the closed stop (opening " + mm(s.opening_min_m) + ")"};
  if (has(s, CHECKOUT_SIGNAL_PADS)) {
    const double low = std::min(s.pad_force_min_n[0], s.pad_force_min_n[1]);
    if (low < c.min_pad_force_n)
      return {CHECKOUT_GRASP_SLIPPED,
              std::string("pad ") + (s.pad_force_min_n[0] < s.pad_force_min_n[1] ? "0" : "1") +
                  " let go (" + newtons(low) + ")"};
  }
  if (has(s, CHECKOUT_SIGNAL_OPENING) && has(closed, CHECKOUT_SIGNAL_OPENING) &&
      closed.opening_m - s.opening_min_m > c.slip_opening_drop_m)
    return {CHECKOUT_GRASP_SLIPPED,
            "opening fell from " + mm(closed.opening_m) + " to " + mm(s.opening_min_m)};
  if (has(s, CHECKOUT_SIGNAL_EFFORT) && has(closed, CHECKOUT_SIGNAL_EFFORT) &&
      closed.effort_n > 0 && s.effort_min_n < c.slip_effort_fraction * closed.effort_n)
    return {CHECKOUT_GRASP_SLIPPED,
            "effort fell from " + newtons(closed.effort_n) + " to " + newtons(s.effort_min_n)};
  return {CHECKOUT_GRASP_HELD, "holding at " + mm(s.opening_m)};
}

nlohmann::json signals_json(const checkout_gripper_signals& s) {
  nlohmann::json j = nlohmann::json::object();
  if (has(s, CHECKOUT_SIGNAL_OPENING)) {
    j["opening_m"] = s.opening_m;
    j["opening_min_m"] = s.opening_min_m;
  }
  if (has(s, CHECKOUT_SIGNAL_EFFORT)) {
    j["effort_n"] = s.effort_n;
    j["effort_min_n"] = s.effort_min_n;
  }
  if (has(s, CHECKOUT_SIGNAL_PADS)) {
    j["pad_force_n"] = {s.pad_force_n[0], s.pad_force_n[1]};
    j["pad_force_min_n"] = {s.pad_force_min_n[0], s.pad_force_min_n[1]};
  }
  if (has(s, CHECKOUT_SIGNAL_WRIST)) {
    j["wrist_force_n"] = {s.wrist_force_n[0], s.wrist_force_n[1], s.wrist_force_n[2]};
    j["wrist_force_max_n"] = s.wrist_force_max_n;
  }
  if (s.motion_fault) j["motion_fault"] = s.motion_fault_message;
  return j;
}

checkout_gripper_signals signals_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("gripper signals: expected a JSON object");
  checkout_gripper_signals s{};
  auto num = [&](const char* key) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_number())
      throw std::invalid_argument(std::string("gripper signals: '") + key + "' must be a number");
    return it->get<double>();
  };
  auto pair = [&](const char* key, double* out, size_t n) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_array() || it->size() != n)
      throw std::invalid_argument(std::string("gripper signals: '") + key +
                                  "' must be an array of " + std::to_string(n) + " numbers");
    for (size_t i = 0; i < n; ++i) {
      if (!(*it)[i].is_number())
        throw std::invalid_argument(std::string("gripper signals: '") + key +
                                    "' must hold numbers");
      out[i] = (*it)[i].get<double>();
    }
  };
  if (j.contains("opening_m")) {
    s.measured |= CHECKOUT_SIGNAL_OPENING;
    s.opening_m = num("opening_m");
    s.opening_min_m = num("opening_min_m");
  }
  if (j.contains("effort_n")) {
    s.measured |= CHECKOUT_SIGNAL_EFFORT;
    s.effort_n = num("effort_n");
    s.effort_min_n = num("effort_min_n");
  }
  if (j.contains("pad_force_n")) {
    s.measured |= CHECKOUT_SIGNAL_PADS;
    pair("pad_force_n", s.pad_force_n, 2);
    pair("pad_force_min_n", s.pad_force_min_n, 2);
  }
  if (j.contains("wrist_force_n")) {
    s.measured |= CHECKOUT_SIGNAL_WRIST;
    pair("wrist_force_n", s.wrist_force_n, 3);
    s.wrist_force_max_n = num("wrist_force_max_n");
  }
  if (j.contains("motion_fault")) {
    if (!j["motion_fault"].is_string())
      throw std::invalid_argument("gripper signals: 'motion_fault' must be a string");
    s.motion_fault = 1;
    const std::string m = j["motion_fault"].get<std::string>();
    const size_t n = std::min(m.size(), sizeof s.motion_fault_message - 1);
    m.copy(s.motion_fault_message, n);
    s.motion_fault_message[n] = '\0';
  }
  return s;
}

}  // namespace checkout::runner
