#include "world.h"

#include "contact_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace checkout::robot_sim {
namespace {

constexpr double kGravity = 9.81;
constexpr double kFingerKp = 5000.0;        // N/m; saturates at the force limit within 8 mm
constexpr double kFingerSpeed = 0.06;       // m/s per finger, about a PR2 gripper's closing rate
constexpr double kFingerTravel = 0.0445;    // per finger, stops 1 mm short of the other pad
constexpr double kOvershoot = 0.02;         // servo target beyond contact, like an effort-limited close
// Stiff pad contacts that dominate the mix (solmix), so a 40 N squeeze of a light item
// sinks about 1 mm, not 5 mm; items and table keep MuJoCo's defaults, which stay stable.
constexpr const char* kPadContact = " solref=\"0.004 1\" solimp=\"0.95 0.99 0.001\" solmix=\"100\"";

std::string vec(double a, double b, double c) {
  std::ostringstream s;
  s.precision(9);
  s << a << ' ' << b << ' ' << c;
  return s.str();
}

const char* geom_type(Shape s) { return s == Shape::kBox ? "box" : s == Shape::kCylinder ? "cylinder" : "capsule"; }

// One body per item, one geom per part. Friction "slide spin roll": the item's pad
// coefficient and the contact-mechanics spin and roll lengths (contact_model.h)
// times `contact_scale`; MuJoCo takes the larger of the two geoms' values, and the
// pads carry none of their own.
void item_body_xml(std::ostringstream& x, const Item& it, int i, double contact_scale) {
  x << "    <body name=\"item" << i << "\" pos=\"" << vec(10 + 0.5 * i, 10, 1) << "\">\n"
    << "      <freejoint name=\"item" << i << "\"/>\n";
  for (size_t k = 0; k < it.parts.size(); ++k) {
    const ItemPart& p = it.parts[k];
    const contact::PartContact c = contact::part_contact(p, it.friction);
    x << "      <geom name=\"item" << i << (k ? "_" + std::to_string(k) : std::string()) << "\" type=\""
      << geom_type(p.shape) << "\" size=\"" << vec(p.half[0], p.half[1], p.shape == Shape::kBox ? p.half[2] : 0)
      << "\" pos=\"" << vec(p.pos[0], p.pos[1], p.pos[2]) << "\" quat=\"" << p.quat[0] << ' ' << p.quat[1] << ' '
      << p.quat[2] << ' ' << p.quat[3] << "\" mass=\"" << p.mass_kg << "\" friction=\""
      << vec(it.friction, contact_scale * c.spin, contact_scale * c.roll) << "\" rgba=\""
      << vec(it.color[0], it.color[1], it.color[2]) << " 1\"/>\n";
  }
  x << "    </body>\n";
}

}  // namespace

Eigen::Isometry3d make_pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = p;
  return t;
}

std::string World::mjcf(const Catalogue& catalogue, const std::vector<int>& items, double contact_scale) {
  using namespace layout;
  std::ostringstream x;
  x.precision(9);
  const double tcx = (kTableX[0] + kTableX[1]) / 2, tcy = (kTableY[0] + kTableY[1]) / 2;
  const double thx = (kTableX[1] - kTableX[0]) / 2, thy = (kTableY[1] - kTableY[0]) / 2;
  const Eigen::Vector3d& b = kBagCentre;
  const double o = kMaxOpening / 2 + kPadThickness / 2;
  x << "<mujoco model=\"checkout_cell\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    // Elliptic cones with a high impratio and multi-point convex contacts keep grasps
    // from creeping; condim 4 adds torsional friction at the pads (facts.md).
    << "  <option timestep=\"0.002\" cone=\"elliptic\" impratio=\"10\" gravity=\"0 0 -9.81\">\n"
    << "    <flag multiccd=\"enable\"/>\n  </option>\n"
    // MuJoCo 2.2.2 sizes the solver's stack from njmax when nstack is not given:
    // 46 M numbers (371 MB), cleared twice per scene, for a measured use of at most
    // 7.4 k (a very-cluttered scene, status_json's physics_use); 2 M is 270 times that.
    // njmax also sizes dense njmax x njmax solver matrices: 3000 made every
    // mj_makeData (two per scene, one inside mj_loadXML) clear 108 MB (efc_AR and its
    // column indices), a tenth of a
    // checkout's CPU. The most any scene used is 135 constraints and 29 contacts;
    // past these limits a motion faults (SimRobot::check_stable), it never truncates.
    << "  <size njmax=\"1000\" nconmax=\"300\" nstack=\"2000000\"/>\n"
    << "  <default><geom condim=\"4\" friction=\"0.1 0.004 0.0001\"/></default>\n"
    << "  <worldbody>\n"
    // The table top collides as a plane (MuJoCo 2.2.2's analytic plane colliders; its
    // convex box-cylinder path launched dropped short cylinders), and is seen as a box.
    // condim 6: the table resists rolling (the larger of its 0.1 mm and the item
    // part's roll length, MuJoCo's mixing). Without it a lying bottle nudged at
    // 7 mm/s rolled on at 7 mm/s for 35 cm and off the edge (work seed 3,
    // very-cluttered #1): handbooks give 0.5-2 mm for hard materials under load
    // (README, "Calibrated contact").
    << "    <geom name=\"table\" type=\"plane\" size=\"0 0 1\" condim=\"6\" friction=\"0.1 0.004 "
    << kTableRollM << "\" rgba=\"0.55 0.42 0.3 1\"/>\n"
    << "    <geom name=\"table_top\" type=\"box\" pos=\"" << vec(tcx, tcy, -0.025) << "\" size=\""
    << vec(thx, thy, 0.025) << "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.55 0.42 0.3 1\"/>\n"
    // The bag's floor is the table plane too (seen as a box): a cylinder let go on a
    // box floor was launched out of the bag by the same box-cylinder path.
    << "    <geom name=\"bag_floor\" type=\"box\" pos=\"" << vec(b.x(), b.y(), b.z() - 0.005)
    << "\" size=\"0.16 0.13 0.005\" contype=\"0\" conaffinity=\"0\" rgba=\"0.7 0.55 0.35 1\"/>\n"
    << "    <geom name=\"bag_wall0\" type=\"box\" pos=\"" << vec(b.x() - 0.165, b.y(), b.z() + 0.13)
    << "\" size=\"0.005 0.13 0.13\" rgba=\"0.7 0.55 0.35 1\"/>\n"
    << "    <geom name=\"bag_wall1\" type=\"box\" pos=\"" << vec(b.x() + 0.165, b.y(), b.z() + 0.13)
    << "\" size=\"0.005 0.13 0.13\" rgba=\"0.7 0.55 0.35 1\"/>\n"
    << "    <geom name=\"bag_wall2\" type=\"box\" pos=\"" << vec(b.x(), b.y() - 0.135, b.z() + 0.13)
    << "\" size=\"0.16 0.005 0.13\" rgba=\"0.7 0.55 0.35 1\"/>\n"
    << "    <geom name=\"bag_wall3\" type=\"box\" pos=\"" << vec(b.x(), b.y() + 0.135, b.z() + 0.13)
    << "\" size=\"0.16 0.005 0.13\" rgba=\"0.7 0.55 0.35 1\"/>\n"
    << "    <site name=\"color_camera\" pos=\""
    << vec(kPresentPoint.x() - kPresentDistance, kPresentPoint.y(), kPresentPoint.z())
    << "\" size=\"0.01\"/>\n"
    << "    <body name=\"wrist_target\" mocap=\"true\" pos=\"0.3 -0.3 0.5\"/>\n"
    << "    <body name=\"hand\" pos=\"0.3 -0.3 0.5\">\n"
    << "      <freejoint name=\"hand\"/>\n"
    << "      <geom name=\"palm\" type=\"box\" pos=\"-0.015 0 0\" size=\"0.015 0.062 0.02\" mass=\"0.6\" rgba=\"0.2 0.2 0.22 1\"/>\n"
    << "      <geom name=\"forearm\" type=\"box\" pos=\"-0.09 0 0\" size=\"0.06 0.03 0.03\" mass=\"0.3\" rgba=\"0.3 0.3 0.32 1\"/>\n"
    << "      <body name=\"finger_l\" pos=\"" << vec(0, o, 0) << "\">\n"
    << "        <joint name=\"finger_l\" type=\"slide\" axis=\"0 -1 0\" limited=\"true\" range=\"0 "
    << kFingerTravel << "\" damping=\"30\" armature=\"0.01\"/>\n"
    << "        <geom name=\"pad_l\" type=\"box\" pos=\"" << vec(kPadLength / 2, 0, 0) << "\" size=\""
    << vec(kPadLength / 2, kPadThickness / 2, kPadWidth / 2)
    << "\" mass=\"0.1\" condim=\"6\" friction=\"0.1 0 0\"" << kPadContact << " rgba=\"0.12 0.12 0.12 1\"/>\n"
    << "      </body>\n"
    << "      <body name=\"finger_r\" pos=\"" << vec(0, -o, 0) << "\">\n"
    << "        <joint name=\"finger_r\" type=\"slide\" axis=\"0 1 0\" limited=\"true\" range=\"0 "
    << kFingerTravel << "\" damping=\"30\" armature=\"0.01\"/>\n"
    << "        <geom name=\"pad_r\" type=\"box\" pos=\"" << vec(kPadLength / 2, 0, 0) << "\" size=\""
    << vec(kPadLength / 2, kPadThickness / 2, kPadWidth / 2)
    << "\" mass=\"0.1\" condim=\"6\" friction=\"0.1 0 0\"" << kPadContact << " rgba=\"0.12 0.12 0.12 1\"/>\n"
    << "      </body>\n"
    << "    </body>\n";
  for (size_t i = 0; i < items.size(); ++i)
    item_body_xml(x, catalogue.items().at(items[i]), static_cast<int>(i), contact_scale);
  x << "  </worldbody>\n"
    << "  <equality>\n"
    << "    <weld body1=\"wrist_target\" body2=\"hand\" solref=\"0.004 1\"/>\n"
    // A stiff coupling keeps the light fingers centred like the PR2's linkage.
    << "    <joint joint1=\"finger_l\" joint2=\"finger_r\" polycoef=\"0 1 0 0 0\" solref=\"0.004 1\"/>\n"
    << "  </equality>\n"
    << "  <actuator>\n"
    << "    <motor name=\"finger_l\" joint=\"finger_l\" ctrllimited=\"true\" ctrlrange=\"-200 200\"/>\n"
    << "    <motor name=\"finger_r\" joint=\"finger_r\" ctrllimited=\"true\" ctrlrange=\"-200 200\"/>\n"
    << "  </actuator>\n"
    << "</mujoco>\n";
  return x.str();
}

World::World(const Catalogue& catalogue, const std::vector<int>& items, double contact_scale) : item_ids_(items) {
  if (items.size() > 24) throw std::invalid_argument("at most 24 items per scene");
  if (!(contact_scale > 0 && contact_scale <= 10)) throw std::invalid_argument("contact_scale must be in (0, 10]");
  const std::string xml = mjcf(catalogue, items, contact_scale);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  if (mj_makeEmptyFileVFS(&vfs, "cell.xml", static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo VFS refused the model file");
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "cell.xml")], xml.data(), xml.size());
  char err[1000] = "";
  m_ = mj_loadXML("cell.xml", &vfs, err, sizeof(err));
  mj_deleteVFS(&vfs);
  if (!m_) throw std::runtime_error(std::string("MuJoCo could not load the cell model: ") + err);
  d_ = mj_makeData(m_);

  auto id = [&](mjtObj type, const std::string& name) {
    const int k = mj_name2id(m_, type, name.c_str());
    if (k < 0) throw std::runtime_error("cell model lacks " + name);
    return k;
  };
  hand_body_ = id(mjOBJ_BODY, "hand");
  hand_qpos_ = m_->jnt_qposadr[id(mjOBJ_JOINT, "hand")];
  hand_dof_ = m_->jnt_dofadr[id(mjOBJ_JOINT, "hand")];
  const char* fingers[2] = {"finger_l", "finger_r"};
  const char* pads[2] = {"pad_l", "pad_r"};
  for (int s = 0; s < 2; ++s) {
    finger_body_[s] = id(mjOBJ_BODY, fingers[s]);
    finger_qpos_[s] = m_->jnt_qposadr[id(mjOBJ_JOINT, fingers[s])];
    finger_dof_[s] = m_->jnt_dofadr[id(mjOBJ_JOINT, fingers[s])];
    pad_geom_[s] = id(mjOBJ_GEOM, pads[s]);
  }
  palm_geom_ = id(mjOBJ_GEOM, "palm");
  table_geom_ = id(mjOBJ_GEOM, "table");
  table_view_geom_ = id(mjOBJ_GEOM, "table_top");
  geom_bag_lo_ = id(mjOBJ_GEOM, "bag_floor");
  geom_bag_hi_ = id(mjOBJ_GEOM, "bag_wall3");
  mocap_ = m_->body_mocapid[id(mjOBJ_BODY, "wrist_target")];
  geom_item_.assign(m_->ngeom, -1);
  geom_part_.assign(m_->ngeom, -1);
  for (size_t i = 0; i < items.size(); ++i) {
    items_.push_back(&catalogue.items().at(items[i]));
    const std::string n = "item" + std::to_string(i);
    item_body_.push_back(id(mjOBJ_BODY, n));
    const int first = id(mjOBJ_GEOM, n);
    for (size_t k = 0; k < items_.back()->parts.size(); ++k) {
      geom_item_[first + k] = static_cast<int>(i);
      geom_part_[first + k] = static_cast<int>(k);
    }
    item_qpos_.push_back(m_->jnt_qposadr[id(mjOBJ_JOINT, n)]);
    item_dof_.push_back(m_->jnt_dofadr[id(mjOBJ_JOINT, n)]);
    parked_.push_back(true);
    park_pose_.push_back(make_pose({10 + 0.5 * i, 10, 1}, Eigen::Quaterniond::Identity()));
  }
  mj_forward(m_, d_);
}

World::~World() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void World::apply_controls() {
  // Gravity compensation of the hand and fingers: the arm carries them, the item
  // hangs on the weld like on a real wrist.
  for (int b : {hand_body_, finger_body_[0], finger_body_[1]}) {
    mjtNum* f = d_->xfrc_applied + 6 * b;
    std::fill(f, f + 6, 0.0);
    f[2] = m_->body_mass[b] * kGravity;
  }
  const double goal = (layout::kMaxOpening - gap_target_) / 2;
  for (int s = 0; s < 2; ++s) {
    const double step = kFingerSpeed * m_->opt.timestep;
    ramp_q_[s] += std::clamp(goal - ramp_q_[s], -step, step);
    // Past the commanded gap when closing, so a blocked finger pushes with the limit.
    const double target = goal >= kFingerTravel - 1e-9 && ramp_q_[s] >= goal - 1e-9
                              ? goal + kOvershoot
                              : ramp_q_[s];
    const double q = d_->qpos[finger_qpos_[s]];
    d_->ctrl[s] = std::clamp(kFingerKp * (target - q), -max_force_, max_force_);
  }
}

void World::step(int n) {
  for (int k = 0; k < n; ++k) {
    apply_controls();
    mj_step(m_, d_);
    for (size_t i = 0; i < parked_.size(); ++i) {
      if (!parked_[i]) continue;
      const Eigen::Isometry3d& p = park_pose_[i];
      const Eigen::Quaterniond q(p.linear());
      mjtNum* qp = d_->qpos + item_qpos_[i];
      qp[0] = p.translation().x(); qp[1] = p.translation().y(); qp[2] = p.translation().z();
      qp[3] = q.w(); qp[4] = q.x(); qp[5] = q.y(); qp[6] = q.z();
      std::fill(d_->qvel + item_dof_[i], d_->qvel + item_dof_[i] + 6, 0.0);
    }
  }
}

void World::set_grip(double gap, double max_force) {
  if (!(max_force > 0 && max_force <= 200)) throw std::invalid_argument("grip force must be in (0, 200] N");
  gap_target_ = std::clamp(gap, 0.0, layout::kMaxOpening);
  max_force_ = max_force;
}

double World::gap() const {
  return layout::kMaxOpening - d_->qpos[finger_qpos_[0]] - d_->qpos[finger_qpos_[1]];
}

void World::set_gap_now(double gap) {
  gap_target_ = std::clamp(gap, 0.0, layout::kMaxOpening);
  const double q = (layout::kMaxOpening - gap_target_) / 2;
  for (int s = 0; s < 2; ++s) {
    d_->qpos[finger_qpos_[s]] = q;
    d_->qvel[finger_dof_[s]] = 0;
    ramp_q_[s] = q;
  }
  mj_forward(m_, d_);
}

void World::set_hand_target(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  for (int k = 0; k < 3; ++k) d_->mocap_pos[3 * mocap_ + k] = pose.translation()[k];
  d_->mocap_quat[4 * mocap_ + 0] = q.w();
  d_->mocap_quat[4 * mocap_ + 1] = q.x();
  d_->mocap_quat[4 * mocap_ + 2] = q.y();
  d_->mocap_quat[4 * mocap_ + 3] = q.z();
}

Eigen::Isometry3d World::hand_target() const {
  const mjtNum* p = d_->mocap_pos + 3 * mocap_;
  const mjtNum* q = d_->mocap_quat + 4 * mocap_;
  return make_pose({p[0], p[1], p[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
}

void World::teleport_hand(const Eigen::Isometry3d& pose) {
  set_hand_target(pose);
  const Eigen::Quaterniond q(pose.linear());
  mjtNum* qp = d_->qpos + hand_qpos_;
  for (int k = 0; k < 3; ++k) qp[k] = pose.translation()[k];
  qp[3] = q.w(); qp[4] = q.x(); qp[5] = q.y(); qp[6] = q.z();
  std::fill(d_->qvel + hand_dof_, d_->qvel + hand_dof_ + 6, 0.0);
  for (int s = 0; s < 2; ++s) d_->qvel[finger_dof_[s]] = 0;
  mj_forward(m_, d_);
}

Eigen::Isometry3d World::hand_pose() const {
  const mjtNum* p = d_->xpos + 3 * hand_body_;
  const mjtNum* q = d_->xquat + 4 * hand_body_;
  return make_pose({p[0], p[1], p[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
}

Eigen::Isometry3d World::item_pose(int i) const {
  const mjtNum* p = d_->xpos + 3 * item_body_[i];
  const mjtNum* q = d_->xquat + 4 * item_body_[i];
  return make_pose({p[0], p[1], p[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
}

Eigen::Vector3d World::item_velocity(int i) const {
  const mjtNum* v = d_->qvel + item_dof_[i];
  return {v[0], v[1], v[2]};
}

void World::set_item_pose(int i, const Eigen::Isometry3d& pose) {
  parked_[i] = false;
  const Eigen::Quaterniond q(pose.linear());
  mjtNum* qp = d_->qpos + item_qpos_[i];
  for (int k = 0; k < 3; ++k) qp[k] = pose.translation()[k];
  qp[3] = q.w(); qp[4] = q.x(); qp[5] = q.y(); qp[6] = q.z();
  std::fill(d_->qvel + item_dof_[i], d_->qvel + item_dof_[i] + 6, 0.0);
  mj_forward(m_, d_);
}

void World::park_item(int i) {
  set_item_pose(i, park_pose_[i]);
  parked_[i] = true;
}

Part World::part_of_geom(int geom, int* item) const {
  if (geom == table_geom_) return Part::kTable;
  if (geom == table_view_geom_) return Part::kTableView;
  if (geom >= geom_bag_lo_ && geom <= geom_bag_hi_) return Part::kBag;
  if (geom == pad_geom_[0]) return Part::kPadLeft;
  if (geom == pad_geom_[1]) return Part::kPadRight;
  if (m_->geom_bodyid[geom] == hand_body_) return Part::kPalm;
  if (geom >= 0 && geom < static_cast<int>(geom_item_.size()) && geom_item_[geom] >= 0) {
    if (item) *item = geom_item_[geom];
    return Part::kItem;
  }
  return Part::kNone;
}

void World::pad_contacts(double min_force, unsigned* left, unsigned* right) const {
  *left = *right = 0;
  const Eigen::Isometry3d to_hand = hand_pose().inverse();
  const double inner = gap() / 2 + layout::kPadThickness / 2;
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& con = d_->contact[c];
    // Only the pads' inner faces grip; a neighbour rubbing a pad's back does not.
    const Eigen::Vector3d at = to_hand * Eigen::Vector3d(con.pos[0], con.pos[1], con.pos[2]);
    if (std::abs(at.y()) > inner) continue;
    mjtNum f[6];
    mj_contactForce(m_, d_, c, f);
    if (f[0] < min_force) continue;
    for (int side = 0; side < 2; ++side) {
      const int g = side == 0 ? con.geom1 : con.geom2, other = side == 0 ? con.geom2 : con.geom1;
      int it = -1;
      if (part_of_geom(other, &it) != Part::kItem) continue;
      if (g == pad_geom_[0]) *left |= 1u << it;
      if (g == pad_geom_[1]) *right |= 1u << it;
    }
  }
}

double World::hand_contact_force(bool* palm_hit, std::string* what) const {
  double total = 0, strongest = 0;
  *palm_hit = false;
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& con = d_->contact[c];
    const Part a = part_of_geom(con.geom1), b = part_of_geom(con.geom2);
    const bool hand_a = a == Part::kPalm || a == Part::kPadLeft || a == Part::kPadRight;
    const bool hand_b = b == Part::kPalm || b == Part::kPadLeft || b == Part::kPadRight;
    if (hand_a == hand_b) continue;
    mjtNum f[6];
    mj_contactForce(m_, d_, c, f);
    total += f[0];
    if ((a == Part::kPalm || b == Part::kPalm) && f[0] > 1.0) *palm_hit = true;
    if (what && f[0] > strongest) {
      strongest = f[0];
      const int hg = hand_a ? con.geom1 : con.geom2, og = hand_a ? con.geom2 : con.geom1;
      int it = -1;
      const Part op = part_of_geom(og, &it);
      const char* hn = mj_id2name(m_, mjOBJ_GEOM, hg);
      std::ostringstream s;
      s.precision(3);
      s << (hn ? hn : "hand") << " on " << (op == Part::kItem ? items_[it]->name : op == Part::kTable ? "table" : "bag")
        << ", " << f[0] << " N";
      *what = s.str();
    }
  }
  return total;
}

double World::max_item_speed() const {
  double v = 0;
  for (int i = 0; i < num_items(); ++i)
    if (!parked_[i]) v = std::max(v, item_velocity(i).norm());
  return v;
}

}  // namespace checkout::robot_sim
