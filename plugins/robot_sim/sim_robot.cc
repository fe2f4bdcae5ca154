#include "sim_robot.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "checkout/plugin_guard.h"
#include "hand_geometry.h"

namespace checkout::robot_sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Hand looking down (approach -z, closing +y): the home and present orientation.
const Eigen::Matrix3d kDown = frame(-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
const Eigen::Vector3d kHome(0.0, -0.45, 0.25);
// How fast descend_until_contact speeds up, m/s^2.
constexpr double kDescentAccel = 1.0;

bool is_hand(Part p) { return p == Part::kPalm || p == Part::kPadLeft || p == Part::kPadRight; }

// Net contact force on the hand (palm and pads) from everything else, base frame:
// what a wrist force sensor reads once the hand's own weight is compensated.
Eigen::Vector3d hand_force(const World& w) {
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  const mjData* d = w.data();
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const bool h1 = is_hand(w.part_of_geom(con.geom1)), h2 = is_hand(w.part_of_geom(con.geom2));
    if (h1 == h2) continue;
    mjtNum f[6];
    mj_contactForce(w.model(), d, c, f);
    // f is in the contact frame (rows: normal from geom1 to geom2, two tangents)
    // and acts on geom2.
    Eigen::Vector3d on2 = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      on2 += f[k] * Eigen::Vector3d(con.frame[3 * k], con.frame[3 * k + 1], con.frame[3 * k + 2]);
    total += h2 ? on2 : -on2;
  }
  return total;
}

// Normal force on each pad's inner face from anything but the hand: a fingertip
// pressure array summed. [0] = the finger on the hand's -y side, [1] = +y.
void pad_forces(const World& w, double out[2]) {
  out[0] = out[1] = 0;
  const mjData* d = w.data();
  const Eigen::Isometry3d to_hand = w.hand_pose().inverse();
  const double inner = w.gap() / 2 + layout::kPadThickness / 2;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    for (int side = 0; side < 2; ++side) {
      const int pad = w.pad_geom(side == 0 ? 1 : 0);  // pad_geom(1) is the -y finger
      if (con.geom1 != pad && con.geom2 != pad) continue;
      if (is_hand(w.part_of_geom(con.geom1 == pad ? con.geom2 : con.geom1))) continue;
      const Eigen::Vector3d at = to_hand * Eigen::Vector3d(con.pos[0], con.pos[1], con.pos[2]);
      if (std::abs(at.y()) > inner) continue;
      mjtNum f[6];
      mj_contactForce(w.model(), d, c, f);
      out[side] += std::max(0.0, static_cast<double>(f[0]));
    }
  }
}

double finger_effort(const World& w) {
  const mjData* d = w.data();
  double e = 0;
  for (int a = 0; a < w.model()->nu && a < 2; ++a) e += std::abs(d->actuator_force[a]);
  return w.model()->nu >= 2 ? e / 2 : e;
}

std::string item_json_name(const World& w, int i) {
  return nlohmann::json{{"name", w.item(i).name}, {"gtin", w.item(i).gtin14}}.dump();
}

}  // namespace

const char* to_string(GraspResult r) {
  switch (r) {
    case GraspResult::kHeld: return "HELD";
    case GraspResult::kMissed: return "MISSED";
    case GraspResult::kSlipped: return "SLIPPED";
    case GraspResult::kTwoItems: return "TWO_ITEMS";
    case GraspResult::kCollision: return "COLLISION";
  }
  return "?";
}

SimConfig SimConfig::parse(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.empty() ? "{}" : text);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("robot_sim config is not JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("robot_sim config must be a JSON object");
  SimConfig c;
  try {
    c.grip_force_n = j.value("grip_force_n", c.grip_force_n);
    c.depth_noise = j.value("depth_noise", c.depth_noise);
    c.color_noise = j.value("color_noise", c.color_noise);
    c.color_crop = j.value("color_crop", c.color_crop);
    c.noise_seed = j.value("noise_seed", c.noise_seed);
    c.items_path = j.value("items", c.items_path);
    c.hide_truth = j.value("hide_truth", c.hide_truth);
    c.contact_scale = j.value("contact_scale", c.contact_scale);
    for (const auto& [key, v] : {std::pair{"head_camera", &c.head_camera}, std::pair{"head_look_at", &c.head_look_at}}) {
      if (!j.contains(key)) continue;
      const auto xyz = j.at(key).get<std::vector<double>>();
      if (xyz.size() != 3) throw std::invalid_argument(std::string(key) + " needs [x, y, z]");
      *v = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("robot_sim config: wrong type: ") + e.what());
  }
  if (!(c.grip_force_n > 0 && c.grip_force_n <= 200))
    throw std::invalid_argument("robot_sim config: grip_force_n must be in (0, 200]");
  if (!(c.contact_scale > 0 && c.contact_scale <= 10))
    throw std::invalid_argument("robot_sim config: contact_scale must be in (0, 10]");
  return c;
}

SimRobot::SimRobot(const SimConfig& config)
    : SimRobot(config, std::make_shared<const Catalogue>(Catalogue::load(
                           config.items_path.empty() ? Catalogue::default_path() : config.items_path))) {}

SimRobot::SimRobot(const SimConfig& config, std::shared_ptr<const Catalogue> catalogue)
    : config_(config),
      catalogue_(std::move(catalogue)),
      depth_(look_at(config.head_camera, config.head_look_at), Pinhole{},
             KinectNoise{.enabled = config.depth_noise}),
      color_(look_at(layout::kPresentPoint - Eigen::Vector3d(layout::kPresentDistance, 0, 0),
                     layout::kPresentPoint),
             ColorCameraModel{.noise = config.color_noise, .crop = config.color_crop}),
      noise_rng_(config.noise_seed) {
  reset_scene(SceneSpec{});
}

void SimRobot::set_grip_force(double newtons) {
  if (!(newtons > 0 && newtons <= 200)) throw sdk::InvalidInput("grip force must be in (0, 200] N");
  config_.grip_force_n = newtons;
}

double SimRobot::hold_with(double newtons) {
  if (!(std::isfinite(newtons) && newtons > 0))
    throw sdk::InvalidInput("set_grip_force: " + std::to_string(newtons) + " N is not a force > 0");
  const double applied = std::min(newtons, config_.grip_force_n);
  world_->set_grip(0, applied);
  run(50);
  return applied;
}

void SimRobot::reset_scene(const SceneSpec& spec) {
  std::mt19937_64 rng(spec.seed * 0x9E3779B97F4A7C15ull + 1);
  const std::vector<int> items = choose_items(spec, *catalogue_, rng);
  if (world_) sim_time_ += world_->time();
  world_ = std::make_unique<World>(*catalogue_, items, config_.contact_scale);
  spec_ = spec;
  held_ = -1;
  grasped_mask_ = 0;
  rolled_last_ = false;
  bagged_ = lost_ = 0;
  bagged_names_.clear();
  lost_names_.clear();
  fault_.reset();
  noise_rng_.seed(config_.noise_seed ^ (spec.seed * 0xD1B54A32D192ED03ull));
  color_noise_ = {KeyedNormals::mix(config_.noise_seed ^ (spec.seed * 0xD1B54A32D192ED03ull)), 0};
  go_home();
  build_scene(*world_, spec, rng);
  // MuJoCo resets a diverged state to qpos0; rebuild rather than hand out a broken scene.
  for (int retry = 1; world_->unstable() && retry <= 3; ++retry) {
    sim_time_ += world_->time();
    world_ = std::make_unique<World>(*catalogue_, items, config_.contact_scale);
    go_home();
    build_scene(*world_, spec, rng);
  }
  if (world_->unstable()) {
    fault_ = "physics went unstable while building the scene";
    throw sdk::Fault(*fault_);
  }
  last_truth_ = {};
  gone_log_.clear();
  gone_.assign(static_cast<size_t>(world_->num_items()), 0);
  for (int i = 0; i < world_->num_items(); ++i) gone_[static_cast<size_t>(i)] = world_->parked(i);
  begin_signals(false);  // what the sensors read with the hand at home
}

void SimRobot::run(int n) {
  for (int k = 0; k < n; ++k) {
    world_->step();
    sample_signals();
  }
}

void SimRobot::begin_signals(bool hold) {
  track_hold_ = false;
  track_wrist_ = false;
  wrist_window_.clear();
  signals_.motion_fault = false;
  signals_.motion_fault_message.clear();
  signals_.wrist_max = 0;
  sample_signals();
  signals_.opening_min = signals_.opening;
  signals_.effort_min = signals_.effort;
  for (int s = 0; s < 2; ++s) {
    signals_.pad_min[s] = signals_.pad[s];
    pad_window_[s].clear();
  }
  grip_window_.clear();
  grip_low_ = std::numeric_limits<double>::infinity();
  track_hold_ = hold;
}

void SimRobot::sample_signals() {
  GripperSignals& g = signals_;
  g.opening = world_->gap();
  g.effort = finger_effort(*world_);
  pad_forces(*world_, g.pad);
  g.wrist = hand_force(*world_);
  if (track_hold_) {
    g.opening_min = std::min(g.opening_min, g.opening);
    g.effort_min = std::min(g.effort_min, g.effort);
    for (int s = 0; s < 2; ++s) {
      pad_window_[s].add(g.pad[s]);
      if (pad_window_[s].full()) g.pad_min[s] = std::min(g.pad_min[s], pad_window_[s].low());
    }
    grip_window_.add(std::min(g.pad[0], g.pad[1]));
    if (grip_window_.full()) grip_low_ = std::min(grip_low_, grip_window_.low());
  }
  if (track_wrist_) {
    // A single-step impulse is not a collision (sustained.h).
    wrist_window_.add(g.wrist.norm());
    if (wrist_window_.full()) g.wrist_max = std::max(g.wrist_max, wrist_window_.high());
  }
}

Outcome SimRobot::judged(Outcome o) {
  last_truth_ = o;
  return o;
}

SimTruth SimRobot::truth() const {
  SimTruth t;
  t.last_result = last_truth_.result;
  t.last_message = last_truth_.message;
  t.held = held_ >= 0 ? world_->item(held_).name : "";
  for (int i = 0; i < world_->num_items(); ++i)
    if (!world_->parked(i) && i != held_) t.on_table.push_back(world_->item(i).name);
  t.bagged = bagged_names_;
  t.lost = lost_names_;
  return t;
}

bool SimRobot::descend_until_contact(const Eigen::Isometry3d& target, double speed, double rise_n) {
  const Eigen::Isometry3d start = world_->hand_target();
  const double base_z = hand_force(*world_).z();
  const Eigen::Vector3d path = target.translation() - start.translation();
  const double dist = path.norm();
  const double dt = world_->model()->opt.timestep;
  // The hand speeds up at kDescentAccel: a step to `speed` from rest pushes the
  // held item's inertia up into the wrist (a 620 g bottle: several newtons for
  // 10 ms), which read as the table and let go of it 25 cm above it.
  int hits = 0;
  for (double s = 0, v = 0; s < dist;) {
    v = std::min(speed, v + kDescentAccel * dt);
    s = std::min(dist, s + v * dt);
    Eigen::Isometry3d now = start;
    if (dist > 0) now.translation() = start.translation() + (s / dist) * path;
    world_->set_hand_target(now);
    world_->step();
    sample_signals();
    hits = signals_.wrist.z() - base_z > rise_n ? hits + 1 : 0;
    if (hits >= 5) {
      world_->set_hand_target(world_->hand_pose());
      return true;
    }
  }
  return false;
}

void SimRobot::check_stable(const char* op) {
  // MuJoCo truncates contacts and constraints past nconmax / njmax with a warning
  // (different physics, silently); the stack is sized with a margin (world.cc).
  const mjData* d = world_->data();
  if (d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0 ||
      d->maxuse_stack > world_->model()->nstack / 2) {
    fault_ = std::string("physics arrays full during ") + op + " (contacts " +
             std::to_string(d->maxuse_con) + ", constraints " + std::to_string(d->maxuse_efc) +
             ", stack " + std::to_string(d->maxuse_stack) + ")";
    throw sdk::Fault(*fault_);
  }
  if (!world_->unstable()) return;
  fault_ = std::string("physics went unstable during ") + op + " (MuJoCo reset the state)";
  throw sdk::Fault(*fault_);
}

void SimRobot::open_gripper(double gap) {
  world_->set_grip(gap, config_.grip_force_n);
  for (int k = 0; k < 400 && std::abs(world_->gap() - gap) > 0.002; ++k) world_->step();
}

void SimRobot::go_home() {
  const Eigen::Isometry3d home = make_pose(kHome, Eigen::Quaterniond(kDown));
  if (held_ >= 0) {
    bool blocked = false;
    move_hand(home, 0.3, 0, &blocked);
    return;
  }
  world_->teleport_hand(home);
  world_->set_grip(layout::kMaxOpening, config_.grip_force_n);
  world_->set_gap_now(layout::kMaxOpening);
}

void SimRobot::move_hand(const Eigen::Isometry3d& target, double speed, double max_force_n, bool* blocked) {
  *blocked = false;
  const Eigen::Isometry3d start = world_->hand_target();
  const Eigen::Quaterniond q0(start.linear()), q1(target.linear());
  const double dist = (target.translation() - start.translation()).norm();
  const double angle = q0.angularDistance(q1);
  const double duration = std::max({dist / speed, angle / 1.5, 0.05});
  const double dt = world_->model()->opt.timestep;
  const int steps = static_cast<int>(std::ceil(duration / dt));
  int hits = 0;
  for (int k = 1; k <= steps; ++k) {
    const double tau = double(k) / steps, s = tau * tau * (3 - 2 * tau);
    const Eigen::Isometry3d now = make_pose(start.translation() + s * (target.translation() - start.translation()), q0.slerp(s, q1));
    world_->set_hand_target(now);
    world_->step();
    sample_signals();
    if (max_force_n <= 0) continue;
    bool palm = false;
    std::string what;
    const double f = world_->hand_contact_force(&palm, &what);
    const double lag = (world_->hand_pose().translation() - now.translation()).norm();
    hits = (f > max_force_n || lag > 0.008) ? hits + 1 : 0;
    if (hits >= 5) {
      *blocked = true;
      std::ostringstream s;
      s.precision(3);
      s << what << ", hand " << lag * 1000 << " mm behind its target";
      block_reason_ = s.str();
      // What a driver can say: its force limit or tracking error, not what it hit.
      std::ostringstream sensed;
      sensed.precision(3);
      sensed << "stopped on contact: " << f << " N on the hand, " << lag * 1000
             << " mm behind its target";
      signals_.motion_fault = true;
      signals_.motion_fault_message = sensed.str();
      world_->set_hand_target(world_->hand_pose());
      return;
    }
  }
}

Outcome SimRobot::execute_grasp(const GraspCommand& g) {
  using namespace layout;
  begin_signals(false);
  // A grasp starts with an open hand: closed on something (two items judged at the
  // last close, say), the fingers open where they are before the hand moves.
  if (std::max(signals_.pad[0], signals_.pad[1]) >= 0.3) {
    open_gripper(kMaxOpening);
    settle(*world_, 0.5);
  }
  const Eigen::Matrix3d R = g.pose.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0)
    throw sdk::InvalidInput("execute_grasp: grasp orientation is not a rotation");
  if (!g.pose.translation().allFinite() || !(g.spread >= 0) || !(g.grasp_depth >= 0))
    throw sdk::InvalidInput("execute_grasp: grasp position, spread or depth not finite and >= 0");
  const Eigen::Vector3d a = R.col(0);
  grasped_mask_ = 0;
  truth_ = LiftVerdict{};
  held_ = -1;
  auto fault = [&](const std::string& why) {
    signals_.motion_fault = true;
    signals_.motion_fault_message = why;
    sample_signals();
    return judged({GraspResult::kCollision, why});
  };
  if (a.z() > 0.2) return fault("approach from below the table surface is unreachable");
  // The planner's hand model (grasp_klingbeil's tip_overshoot, finger_clearance):
  // fingertips 5 mm past the contacts, fingers opened past the spread.
  const double gap_open = std::clamp(g.spread + 0.02, 0.03, kMaxOpening);
  Eigen::Isometry3d hand = make_pose(g.pose.translation() - (kPadLength - 0.005) * a, Eigen::Quaterniond(R));
  // Keep the fingertips 3 mm above the table: back off along the approach.
  const double low = lowest_z(hand, gap_open);
  if (low < 0.003) {
    if (a.z() < -0.2) hand.translation() -= a * (0.003 - low) / (-a.z());
    else hand.translation().z() += 0.003 - low;
  }
  Eigen::Isometry3d pre = hand;
  pre.translation() -= 0.10 * a;
  world_->teleport_hand(pre);
  world_->set_grip(gap_open, config_.grip_force_n);
  world_->set_gap_now(gap_open);
  mj_forward(world_->model(), world_->data());
  for (int c = 0; c < world_->data()->ncon; ++c) {
    const mjContact& con = world_->data()->contact[c];
    const Part pa = world_->part_of_geom(con.geom1), pb = world_->part_of_geom(con.geom2);
    const bool ha = pa == Part::kPalm || pa == Part::kPadLeft || pa == Part::kPadRight;
    const bool hb = pb == Part::kPalm || pb == Part::kPadLeft || pb == Part::kPadRight;
    if (ha != hb && con.dist < -0.001) {
      go_home();
      return fault("pre-grasp pose is inside the scene");
    }
  }
  // The grasp's own estimate of where the item will sit in the hand: the planned
  // contact midpoint, in the hand frame as executed (after any back-off above).
  grip_in_hand_ = hand.inverse() * g.pose.translation();
  grip_spread_ = g.spread;
  grasp_xy_ = g.pose.translation();
  grasp_approach_ = a;
  grasp_closing_ = R.col(1);
  bool blocked = false;
  track_wrist_ = true;
  move_hand(hand, 0.15, 25.0, &blocked);
  track_wrist_ = false;
  if (blocked) {
    const GripperSignals approach = signals_;
    move_hand(pre, 0.2, 0, &blocked);
    go_home();
    settle(*world_, 1.0);
    sample_signals();
    signals_.motion_fault = true;
    signals_.motion_fault_message = approach.motion_fault_message;
    signals_.wrist_max = approach.wrist_max;
    return judged({GraspResult::kCollision, "blocked on approach: " + block_reason_});
  }
  world_->set_grip(0, config_.grip_force_n);
  double last = world_->gap();
  for (int k = 0, calm = 0; k < 750 && calm < 25; ++k) {
    world_->step();
    calm = std::abs(world_->gap() - last) < 2e-6 ? calm + 1 : 0;
    last = world_->gap();
  }
  sample_signals();
  signals_.opening_min = signals_.opening;
  signals_.effort_min = signals_.effort;
  for (int k = 0; k < 2; ++k) {
    signals_.pad_min[k] = signals_.pad[k];
    pad_window_[k].clear();
  }
  unsigned left = 0, right = 0;
  world_->pad_contacts(0.3, &left, &right);
  const double gap = world_->gap();
  check_stable("execute_grasp");
  std::ostringstream msg;
  msg.precision(3);
  if (gap < 0.003 || (left | right) == 0) {
    msg << "fingers closed on nothing (gap " << gap * 1000 << " mm)";
    return judged({GraspResult::kMissed, msg.str()});
  }
  grasped_mask_ = left | right;
  const unsigned both = left & right;
  if (std::popcount(grasped_mask_) >= 2 && left && right && std::popcount(both) != 1) {
    msg << "fingers closed on two items";
    for (int i = 0; i < world_->num_items(); ++i)
      if (grasped_mask_ & (1u << i)) msg << ' ' << world_->item(i).name;
    return judged({GraspResult::kTwoItems, msg.str()});
  }
  if (both == 0) {
    msg << "only one finger touches the item (gap " << gap * 1000 << " mm)";
    return judged({GraspResult::kMissed, msg.str()});
  }
  const int it = std::countr_zero(both);
  // How far the pads' centre line passes from the centre of mass: the lever of the
  // gravity torque the pads' friction must hold on the lift.
  Eigen::Vector3d com = world_->item_pose(it).translation() - g.pose.translation();
  com.z() = 0;
  Eigen::Vector3d closing = R.col(1);
  closing.z() = 0;
  if (closing.norm() > 1e-6) com -= com.dot(closing.normalized()) * closing.normalized();
  const double lever = com.norm();
  msg << "closed on " << world_->item(it).name << " at " << gap * 1000 << " mm, " << lever * 1000
      << " mm from its centre";
  return judged({GraspResult::kHeld, msg.str()});
}

int SimRobot::find_held(unsigned* in_hand) const {
  unsigned left = 0, right = 0;
  world_->pad_contacts(0.3, &left, &right);
  *in_hand = left | right;
  const unsigned both = left & right;
  return both ? std::countr_zero(both) : -1;
}

Outcome SimRobot::lift() {
  begin_signals(true);
  const int n = world_->num_items();
  std::vector<double> z0(n);
  for (int i = 0; i < n; ++i) z0[i] = world_->item_pose(i).translation().z();
  const int main_item = grasped_mask_ ? std::countr_zero(grasped_mask_) : -1;
  const Eigen::Isometry3d rel0 = main_item >= 0
                                     ? world_->hand_pose().inverse() * world_->item_pose(main_item)
                                     : Eigen::Isometry3d::Identity();
  const LiftSnapshot before = snapshot_for_judge(*world_);
  Eigen::Isometry3d up = world_->hand_target();
  up.translation().z() += 0.20;
  bool blocked = false;
  // 20 cm in 1.5 s (peak 0.53 m/s^2, a PR2-like pace), then hold 1 s. The driver
  // lifts whatever the runner judged held; only the truth below knows better.
  move_hand(up, 0.2 / 1.5, 0, &blocked);
  run(500);
  truth_ = judge_lift(*world_, before);
  if (main_item < 0) return judged({GraspResult::kMissed, "lift: the gripper closed on nothing"});
  // Up with the hand: pinched by both pads, or risen with it (a long item may pivot
  // between the pads and hang, so its centre rises less than the hand).
  unsigned pinched = 0;
  const int between = find_held(&pinched);
  check_stable("lift");
  std::vector<int> lifted;
  for (int i = 0; i < n; ++i)
    if (!world_->parked(i) && (i == between || world_->item_pose(i).translation().z() - z0[i] > 0.05))
      lifted.push_back(i);
  std::ostringstream msg;
  msg.precision(3);
  if (lifted.empty()) {
    held_ = -1;
    settle(*world_, 1.5);
    msg << world_->item(main_item).name << " slipped out during the lift";
    return judged({GraspResult::kSlipped, msg.str()});
  }
  held_ = between >= 0 ? between : lifted.front();
  if (lifted.size() >= 2) {
    msg << "lifted " << lifted.size() << " items:";
    for (int i : lifted) msg << ' ' << world_->item(i).name;
    return judged({GraspResult::kTwoItems, msg.str()});
  }
  if (between < 0) {
    // Risen but no longer pinched: it rests on something the hand carries (a finger).
    held_ = -1;
    msg << world_->item(lifted.front()).name << " lost the grip during the lift";
    settle(*world_, 1.5);
    return judged({GraspResult::kSlipped, msg.str()});
  }
  const Eigen::Isometry3d rel1 = world_->hand_pose().inverse() * world_->item_pose(held_);
  msg << "holding " << world_->item(held_).name << ", slip "
      << (rel1.translation() - rel0.translation()).norm() * 1000 << " mm";
  return judged({GraspResult::kHeld, msg.str()});
}

Outcome SimRobot::present(double wrist_angle, int presentation, ColorImage* image) {
  if (!std::isfinite(wrist_angle)) throw sdk::InvalidInput("present: wrist_angle is not finite");
  if (presentation < CHECKOUT_PRESENT_UPRIGHT || presentation > CHECKOUT_PRESENT_TILTED)
    throw sdk::InvalidInput("present: presentation " + std::to_string(presentation) + " is unknown");
  begin_signals(true);
  Outcome out{GraspResult::kHeld, held_ >= 0 ? "holding " + world_->item(held_).name : ""};
  // The grasp point (not the item's true centre) goes to the camera's focus.
  // The camera looks along +x at the presentation point: flipped, the fingers
  // point back at it; tilted, halfway down.
  const Eigen::Matrix3d base =
      presentation == CHECKOUT_PRESENT_FLIPPED
          ? frame(-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY())
      : presentation == CHECKOUT_PRESENT_TILTED
          ? frame(Eigen::Vector3d(-1, 0, -1).normalized(), Eigen::Vector3d::UnitY())
          : kDown;
  const Eigen::Matrix3d rot =
      base * Eigen::AngleAxisd(wrist_angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() = rot;
  target.translation() = layout::kPresentPoint - rot * grip_in_hand_;
  bool blocked = false;
  move_hand(target, 0.3, 0, &blocked);
  run(150);
  check_stable("present");
  if (held_ < 0) {
    out = {GraspResult::kSlipped, "nothing in the hand"};
  } else {
    unsigned mask = 0;
    const int now = find_held(&mask);
    if (now != held_) {
      const std::string name = world_->item(held_).name;
      const int dropped = held_;
      held_ = -1;
      settle(*world_, 2.0);
      const bool lost = world_->parked(dropped);
      if (lost) {
        ++lost_;
        lost_names_.push_back(name);
      }
      out = {GraspResult::kSlipped, name + (lost ? " slipped during rotation and fell off the table"
                                                 : " slipped during rotation onto the table")};
    }
  }
  sample_signals();
  color_.render(primitives_of(*world_), color_noise_, image);
  ++color_noise_.frame;
  return judged(out);
}

// The hand's lowest point may not go below `clearance` above the table.
void SimRobot::end_motion(const std::string& op, int held_before) noexcept {
  try {
    for (int i = 0; i < world_->num_items(); ++i)
      if (i != held_ && !world_->parked(i) && off_table(world_->item_pose(i).translation()))
        world_->park_item(i);
  } catch (...) {
    // A fault in the operation is the one that counts.
  }
  note_gone(op, held_before);
}

void SimRobot::note_gone(const std::string& op, int held_before) noexcept {
  try {
    for (int i = 0; i < world_->num_items() && static_cast<size_t>(i) < gone_.size(); ++i) {
      if (gone_[static_cast<size_t>(i)] || !world_->parked(i)) continue;
      gone_[static_cast<size_t>(i)] = 1;
      gone_log_.push_back({op, world_->item(i).name, i == held_before});
    }
  } catch (...) {
    // Truth for experiments only: a log entry lost is better than a driver that
    // dies unwinding a fault.
  }
}

bool SimRobot::on_table(int i) const { return !world_->parked(i) && i != held_; }

bool SimRobot::table_empty() const {
  for (int i = 0; i < world_->num_items(); ++i)
    if (on_table(i)) return false;
  return true;
}

std::string SimRobot::status_json() const {
  nlohmann::json j;
  j["fault"] = fault_ ? nlohmann::json(*fault_) : nlohmann::json(nullptr);
  j["scenario"] = spec_.scenario;
  j["seed"] = spec_.seed;
  j["sim_time_s"] = sim_time();
  j["grip_force_n"] = config_.grip_force_n;
  j["hide_truth"] = config_.hide_truth;
  // High-water marks of MuJoCo's preallocated contact and constraint arrays in this
  // scene (sizes in world.cc): the margin to the limits.
  j["physics_use"] = {
      {"contacts", world_->data()->maxuse_con},    {"contacts_max", world_->model()->nconmax},
      {"constraints", world_->data()->maxuse_efc}, {"constraints_max", world_->model()->njmax},
      {"stack", world_->data()->maxuse_stack},     {"stack_max", world_->model()->nstack}};
  if (config_.hide_truth) return j.dump();
  j["last_outcome"] = {{"result", to_string(last_truth_.result)}, {"message", last_truth_.message}};
  j["held"] = held_ >= 0 ? nlohmann::json::parse(item_json_name(*world_, held_)) : nlohmann::json(nullptr);
  j["on_table"] = nlohmann::json::array();
  for (int i = 0; i < world_->num_items(); ++i) {
    if (!on_table(i)) continue;
    // Where it lies, to the mm: an item out of the head camera's view is on the table too.
    nlohmann::json it = nlohmann::json::parse(item_json_name(*world_, i));
    const Eigen::Vector3d at = world_->item_pose(i).translation();
    it["pos_m"] = {std::round(at.x() * 1e3) / 1e3, std::round(at.y() * 1e3) / 1e3,
                   std::round(at.z() * 1e3) / 1e3};
    j["on_table"].push_back(it);
  }
  j["bagged"] = bagged_;
  j["lost"] = lost_;
  j["bagged_items"] = bagged_names_;
  j["lost_items"] = lost_names_;
  j["gone"] = nlohmann::json::array();
  for (const Gone& g : gone_log_)
    j["gone"].push_back({{"op", g.op}, {"item", g.item}, {"held", g.held}});
  j["truth"] = {{"lift", truth_.to_json()}};
  return j.dump();
}

void SimRobot::capture(DepthImage* out) {
  if (held_ < 0) go_home();
  depth_.render(primitives_of(*world_), noise_rng_, out);
}

}  // namespace checkout::robot_sim
