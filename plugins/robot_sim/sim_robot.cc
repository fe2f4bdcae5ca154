#include "sim_robot.h"

#include <algorithm>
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
  restart_minima();
  grip_window_.clear();
  grip_low_ = std::numeric_limits<double>::infinity();
  track_hold_ = hold;
}

void SimRobot::restart_minima() {
  sample_signals();
  signals_.opening_min = signals_.opening;
  signals_.effort_min = signals_.effort;
  for (int s = 0; s < 2; ++s) {
    signals_.pad_min[s] = signals_.pad[s];
    pad_window_[s].clear();
  }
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
