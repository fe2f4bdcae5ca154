#include "sim_robot.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "checkout/plugin_guard.h"

namespace checkout::robot_sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d frame(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  Eigen::Matrix3d r;
  r.col(0) = x.normalized();
  r.col(1) = (y - y.dot(r.col(0)) * r.col(0)).normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  return r;
}

// Hand looking down (approach -z, closing +y): the home and present orientation.
const Eigen::Matrix3d kDown = frame(-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
const Eigen::Vector3d kHome(0.0, -0.45, 0.25);

// Lowest point of palm and pads for a hand pose and finger gap.
double lowest_z(const Eigen::Isometry3d& hand, double gap) {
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
    c.noise_seed = j.value("noise_seed", c.noise_seed);
    c.items_path = j.value("items", c.items_path);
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
      color_(look_at(layout::kPresentPoint - Eigen::Vector3d(layout::kPresentDistance, 0, 0), layout::kPresentPoint),
             ColorCameraModel{.noise = config.color_noise}),
      noise_rng_(config.noise_seed) {
  reset_scene(SceneSpec{});
}

void SimRobot::set_grip_force(double newtons) {
  if (!(newtons > 0 && newtons <= 200)) throw sdk::InvalidInput("grip force must be in (0, 200] N");
  config_.grip_force_n = newtons;
}

void SimRobot::reset_scene(const SceneSpec& spec) {
  std::mt19937_64 rng(spec.seed * 0x9E3779B97F4A7C15ull + 1);
  const std::vector<int> items = choose_items(spec, *catalogue_, rng);
  if (world_) sim_time_ += world_->time();
  world_ = std::make_unique<World>(*catalogue_, items, config_.contact_scale);
  spec_ = spec;
  held_ = -1;
  grasped_mask_ = 0;
  bagged_ = lost_ = 0;
  bagged_names_.clear();
  lost_names_.clear();
  fault_.reset();
  noise_rng_.seed(config_.noise_seed ^ (spec.seed * 0xD1B54A32D192ED03ull));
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
}

void SimRobot::check_stable(const char* op) {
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
      world_->set_hand_target(world_->hand_pose());
      return;
    }
  }
}

Outcome SimRobot::execute_grasp(const GraspCommand& g) {
  using namespace layout;
  if (held_ >= 0) throw sdk::Fault("execute_grasp: the hand still holds " + world_->item(held_).name);
  const Eigen::Matrix3d R = g.pose.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0)
    throw sdk::InvalidInput("execute_grasp: grasp orientation is not a rotation");
  if (!g.pose.translation().allFinite() || !(g.spread >= 0) || !(g.grasp_depth >= 0))
    throw sdk::InvalidInput("execute_grasp: grasp position, spread or depth not finite and >= 0");
  const Eigen::Vector3d a = R.col(0);
  grasped_mask_ = 0;
  truth_ = LiftVerdict{};
  if (a.z() > 0.2) return {GraspResult::kCollision, "approach from below the table surface is unreachable"};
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
      return {GraspResult::kCollision, "pre-grasp pose is inside the scene"};
    }
  }
  bool blocked = false;
  move_hand(hand, 0.15, 25.0, &blocked);
  if (blocked) {
    move_hand(pre, 0.2, 0, &blocked);
    go_home();
    settle(*world_, 1.0);
    return {GraspResult::kCollision, "blocked on approach: " + block_reason_};
  }
  world_->set_grip(0, config_.grip_force_n);
  double last = world_->gap();
  for (int k = 0, calm = 0; k < 750 && calm < 25; ++k) {
    world_->step();
    calm = std::abs(world_->gap() - last) < 2e-6 ? calm + 1 : 0;
    last = world_->gap();
  }
  unsigned left = 0, right = 0;
  world_->pad_contacts(0.3, &left, &right);
  const double gap = world_->gap();
  check_stable("execute_grasp");
  std::ostringstream msg;
  msg.precision(3);
  if (gap < 0.003 || (left | right) == 0) {
    msg << "fingers closed on nothing (gap " << gap * 1000 << " mm)";
    return {GraspResult::kMissed, msg.str()};
  }
  grasped_mask_ = left | right;
  const unsigned both = left & right;
  if (std::popcount(grasped_mask_) >= 2 && left && right && std::popcount(both) != 1) {
    msg << "fingers closed on two items";
    for (int i = 0; i < world_->num_items(); ++i)
      if (grasped_mask_ & (1u << i)) msg << ' ' << world_->item(i).name;
    return {GraspResult::kTwoItems, msg.str()};
  }
  if (both == 0) {
    msg << "only one finger touches the item (gap " << gap * 1000 << " mm)";
    return {GraspResult::kMissed, msg.str()};
  }
  const int it = std::countr_zero(both);
  grasp_xy_ = world_->item_pose(it).translation();
  grasp_approach_ = a;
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
  return {GraspResult::kHeld, msg.str()};
}

int SimRobot::find_held(unsigned* in_hand) const {
  unsigned left = 0, right = 0;
  world_->pad_contacts(0.3, &left, &right);
  *in_hand = left | right;
  const unsigned both = left & right;
  return both ? std::countr_zero(both) : -1;
}

Outcome SimRobot::lift() {
  if (grasped_mask_ == 0) return {GraspResult::kMissed, "lift: the gripper closed on nothing"};
  const int n = world_->num_items();
  std::vector<double> z0(n);
  for (int i = 0; i < n; ++i) z0[i] = world_->item_pose(i).translation().z();
  const int main_item = std::countr_zero(grasped_mask_);
  const Eigen::Isometry3d rel0 = world_->hand_pose().inverse() * world_->item_pose(main_item);
  const LiftSnapshot before = snapshot_for_judge(*world_);
  Eigen::Isometry3d up = world_->hand_target();
  up.translation().z() += 0.20;
  bool blocked = false;
  // 20 cm in 1.5 s (peak 0.53 m/s^2, a PR2-like pace), then hold 1 s.
  move_hand(up, 0.2 / 1.5, 0, &blocked);
  world_->step(500);
  // Up with the hand: pinched by both pads, or risen with it (a long item may pivot
  // between the pads and hang, so its centre rises less than the hand).
  unsigned pinched = 0;
  const int between = find_held(&pinched);
  check_stable("lift");
  truth_ = judge_lift(*world_, before);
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
    return {GraspResult::kSlipped, msg.str()};
  }
  held_ = between >= 0 ? between : lifted.front();
  if (lifted.size() >= 2) {
    msg << "lifted " << lifted.size() << " items:";
    for (int i : lifted) msg << ' ' << world_->item(i).name;
    return {GraspResult::kTwoItems, msg.str()};
  }
  if (between < 0) {
    // Risen but no longer pinched: it rests on something the hand carries (a finger).
    held_ = -1;
    msg << world_->item(lifted.front()).name << " lost the grip during the lift";
    settle(*world_, 1.5);
    return {GraspResult::kSlipped, msg.str()};
  }
  const Eigen::Isometry3d rel1 = world_->hand_pose().inverse() * world_->item_pose(held_);
  msg << "holding " << world_->item(held_).name << ", slip "
      << (rel1.translation() - rel0.translation()).norm() * 1000 << " mm";
  return {GraspResult::kHeld, msg.str()};
}

Outcome SimRobot::present(double wrist_angle, bool flipped, ColorImage* image) {
  if (!std::isfinite(wrist_angle)) throw sdk::InvalidInput("present: wrist_angle is not finite");
  Outcome out{GraspResult::kHeld, ""};
  if (held_ < 0) {
    out = {GraspResult::kSlipped, "nothing in the hand"};
  } else {
    const Eigen::Vector3d c_h = world_->hand_pose().inverse() * world_->item_pose(held_).translation();
    const Eigen::Matrix3d base = flipped ? frame(-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()) : kDown;
    const Eigen::Matrix3d rot = base * Eigen::AngleAxisd(wrist_angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = rot;
    target.translation() = layout::kPresentPoint - rot * c_h;
    bool blocked = false;
    move_hand(target, 0.3, 0, &blocked);
    world_->step(150);
    check_stable("present");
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
  color_.render(primitives_of(*world_), noise_rng_, image);
  return out;
}

Outcome SimRobot::place_back() {
  if (held_ < 0) return {GraspResult::kSlipped, "place_back: nothing in the hand"};
  const int it = held_;
  const Eigen::Isometry3d hand_now = world_->hand_pose();
  const Eigen::Isometry3d rel = hand_now.inverse() * world_->item_pose(it);
  Eigen::Vector3d y0 = hand_now.linear().col(1);
  y0.z() = 0;
  if (y0.norm() < 0.2) y0 = Eigen::Vector3d::UnitY();
  y0.normalize();
  // Turn the item a quarter turn about the closing axis so it lands on another face.
  Eigen::Matrix3d rot;
  if (std::abs(grasp_approach_.z()) > 0.7) rot = frame(Eigen::Vector3d::UnitZ().cross(y0), y0);
  else rot = frame(-Eigen::Vector3d::UnitZ(), y0);
  const Eigen::Matrix3d item_rot = rot * rel.linear();
  const double ext = support(world_->item(it), item_rot, Eigen::Vector3d::UnitZ());
  Eigen::Isometry3d hand = Eigen::Isometry3d::Identity();
  hand.linear() = rot;
  hand.translation() = Eigen::Vector3d(grasp_xy_.x(), grasp_xy_.y(), ext + 0.012) - rot * rel.translation();
  const double low = lowest_z(hand, world_->gap());
  if (low < 0.004) hand.translation().z() += 0.004 - low;
  Eigen::Isometry3d above = hand;
  above.translation().z() += 0.15;
  bool blocked = false;
  move_hand(above, 0.3, 0, &blocked);
  move_hand(hand, 0.15, 30.0, &blocked);
  open_gripper(layout::kMaxOpening);
  world_->step(100);
  Eigen::Isometry3d back = world_->hand_target();
  back.translation() -= 0.08 * rot.col(0);
  back.translation().z() += 0.05;
  held_ = -1;
  move_hand(back, 0.2, 0, &blocked);
  go_home();
  settle(*world_, 2.0);
  check_stable("place_back");
  if (world_->parked(it)) {
    ++lost_;
    lost_names_.push_back(world_->item(it).name);
    return {GraspResult::kSlipped, world_->item(it).name + " fell off the table while placed back"};
  }
  return {GraspResult::kHeld, "placed " + world_->item(it).name + " back turned 90 deg"};
}

void SimRobot::drop_in_bag() {
  if (held_ < 0) throw sdk::Fault("drop_in_bag: the gripper holds nothing");
  const int it = held_;
  const Eigen::Isometry3d rel = world_->hand_pose().inverse() * world_->item_pose(it);
  Eigen::Isometry3d t = world_->hand_target();
  t.translation().z() = std::max(t.translation().z(), 0.30);
  bool blocked = false;
  move_hand(t, 0.3, 0, &blocked);
  const Eigen::Matrix3d rot = t.linear();
  t.translation() = layout::kBagCentre + Eigen::Vector3d(0, 0, 0.40) - rot * rel.translation();
  move_hand(t, 0.3, 0, &blocked);
  // Lower the item into the bag, its bottom 2 cm above the floor, before letting
  // go: dropped from above the rim, a bouncy item can land beside the bag.
  const double ext = support(world_->item(it), rot * rel.linear(), Eigen::Vector3d::UnitZ());
  Eigen::Isometry3d inside = t;
  inside.translation().z() -= 0.40 - (ext + 0.02);
  move_hand(inside, 0.2, 0, &blocked);
  unsigned mask = 0;
  if (find_held(&mask) != it) {
    held_ = -1;
    go_home();
    settle(*world_, 2.0);
    if (world_->parked(it)) {
      ++lost_;
      lost_names_.push_back(world_->item(it).name);
    }
    throw sdk::Fault("drop_in_bag: " + world_->item(it).name + " slipped out of the hand on the way to the bag");
  }
  open_gripper(layout::kMaxOpening);
  world_->step(400);
  check_stable("drop_in_bag");
  held_ = -1;
  const Eigen::Vector3d& b = layout::kBagCentre;
  bool in_bag = false;
  for (int i = 0; i < world_->num_items(); ++i) {
    if (world_->parked(i)) continue;
    const Eigen::Vector3d p = world_->item_pose(i).translation();
    if (std::abs(p.x() - b.x()) < 0.17 && std::abs(p.y() - b.y()) < 0.14 && p.z() < b.z() + 0.28) {
      world_->park_item(i);
      ++bagged_;
      bagged_names_.push_back(world_->item(i).name);
      in_bag = in_bag || i == it;
    }
  }
  move_hand(t, 0.3, 0, &blocked);
  go_home();
  if (!in_bag) {
    settle(*world_, 1.0);
    if (world_->parked(it)) {
      ++lost_;
      lost_names_.push_back(world_->item(it).name);
    }
    throw sdk::Fault("drop_in_bag: " + world_->item(it).name + " missed the bag");
  }
}

bool SimRobot::table_empty() const {
  for (int i = 0; i < world_->num_items(); ++i)
    if (!world_->parked(i) && i != held_) return false;
  return true;
}

std::string SimRobot::status_json() const {
  nlohmann::json j;
  j["fault"] = fault_ ? nlohmann::json(*fault_) : nlohmann::json(nullptr);
  j["scenario"] = spec_.scenario;
  j["seed"] = spec_.seed;
  j["sim_time_s"] = sim_time();
  j["grip_force_n"] = config_.grip_force_n;
  j["held"] = held_ >= 0 ? nlohmann::json::parse(item_json_name(*world_, held_)) : nlohmann::json(nullptr);
  j["on_table"] = nlohmann::json::array();
  for (int i = 0; i < world_->num_items(); ++i)
    if (!world_->parked(i) && i != held_) j["on_table"].push_back(nlohmann::json::parse(item_json_name(*world_, i)));
  j["bagged"] = bagged_;
  j["lost"] = lost_;
  j["bagged_items"] = bagged_names_;
  j["lost_items"] = lost_names_;
  j["truth"] = {{"lift", truth_.to_json()}};
  return j.dump();
}

void SimRobot::capture(DepthImage* out) {
  if (held_ < 0) go_home();
  depth_.render(primitives_of(*world_), noise_rng_, out);
}

}  // namespace checkout::robot_sim
