// The robot_driver plugin: checkout_robot_driver_ops over SimRobot.
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "checkout/plugin.h"
#include "checkout/plugin_guard.h"
#include "label_truth.h"
#include "sim_robot.h"

namespace checkout::robot_sim {
namespace {

using sdk::guard;
using sdk::self_as;

// The driver's own key (SimConfig ignores it): "realtime": true paces every
// operation so that simulated time never runs ahead of the wall clock, like a
// robot for a demonstration. Off, the simulator runs as fast as it can.
bool realtime_of(const char* config) {
  const nlohmann::json j = nlohmann::json::parse(config && *config ? config : "{}", nullptr, false);
  if (!j.is_object() || !j.contains("realtime")) return false;
  if (!j.at("realtime").is_boolean())
    throw std::invalid_argument("robot_sim config: realtime must be true or false");
  return j.at("realtime").get<bool>();
}

struct Driver : sdk::Instance {
  explicit Driver(const char* config)
      : robot(SimConfig::parse(config)), realtime(realtime_of(config)) {}
  SimRobot robot;
  bool realtime = false;
  std::chrono::steady_clock::time_point wall0 = std::chrono::steady_clock::now();
  double sim0 = robot.sim_time();
  DepthImage frame;
  ColorImage image;
  std::string status;
  uint64_t frames = 0;
  /// Wall time and calls per operation since the driver was made (status_json's
  /// "op_wall_ms": the per-stage table of an experiment).
  nlohmann::json op_totals = nlohmann::json::object();

  /// Truth for experiments (not with hide_truth): per scan of a held item (the
  /// presents from wrist 0 unflipped on), how well its label could be seen in its
  /// best view, and what ended the scan (status_json's "label_scans").
  nlohmann::json label_scans = nlohmann::json::array();
  bool scanning = false;

  void note_view(double wrist_angle, bool flipped) {
    const int item = robot.held_item();
    if (robot.hides_truth()) return;
    if (item < 0) {  // it slipped during this present
      end_scan("slipped");
      return;
    }
    const LabelSight s = label_sight(primitives_of(robot.world()), item,
                                     robot.color_camera().pose(), robot.color_camera().model().k);
    if (!scanning || (wrist_angle == 0 && !flipped)) {
      label_scans.push_back({{"item", robot.world().item(item).name},
                             {"labelled", s.labelled},
                             {"views", 0},
                             {"best_row", 0.0},
                             {"best_view", -1},
                             {"px_per_module", 0.0},
                             {"facing_deg", 180.0},
                             {"hidden_by", "the item itself"},
                             {"ended", "open"}});
      scanning = true;
    }
    nlohmann::json& scan = label_scans.back();
    const int view = scan["views"].get<int>();
    scan["views"] = view + 1;
    if (s.best_row > scan["best_row"].get<double>() ||
        (s.best_row == scan["best_row"].get<double>() && s.best_row > 0 &&
         s.px_per_module > scan["px_per_module"].get<double>())) {
      scan["best_row"] = s.best_row;
      scan["best_view"] = view;
      scan["px_per_module"] = std::round(100 * s.px_per_module) / 100;
      scan["facing_deg"] = std::round(s.facing_deg);
      scan["hidden_by"] = s.hidden_by;
    }
  }
  // The scan in progress ends with this operation (bagged, placed back, ...).
  void end_scan(const char* how) {
    if (scanning) label_scans.back()["ended"] = how;
    scanning = false;
  }

  void report(const char* op, std::chrono::steady_clock::time_point t0) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    last_report =
        nlohmann::json{{"op", op}, {"wall_ms", ms}, {"sim_time_s", robot.sim_time()}}.dump();
    nlohmann::json& t = op_totals[op];
    if (t.is_null()) t = {{"ms", 0.0}, {"calls", 0}};
    t["ms"] = t["ms"].get<double>() + ms;
    t["calls"] = t["calls"].get<int>() + 1;
    // After the measurement: op_wall_ms stays the simulator's own cost.
    if (realtime)
      std::this_thread::sleep_until(wall0 +
                                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(robot.sim_time() - sim0)));
  }
};

// The simulator's own verdict names items from its true state; with hide_truth
// the host gets none of it and judges from gripper_signals.
void fill(checkout_grasp_outcome* out, const Outcome& o, const SimRobot& robot) {
  if (robot.hides_truth()) {
    out->result = CHECKOUT_GRASP_UNJUDGED;
    sdk::copy_cstr(out->message, sizeof(out->message), "");
    return;
  }
  out->result = static_cast<int32_t>(o.result);
  sdk::copy_cstr(out->message, sizeof(out->message), o.message);
}

Eigen::Isometry3d pose_of(const checkout_pose& p) {
  const Eigen::Quaterniond q(p.orientation[0], p.orientation[1], p.orientation[2],
                             p.orientation[3]);
  if (!(std::abs(q.norm() - 1.0) < 1e-3))
    throw sdk::InvalidInput("grasp pose quaternion is not unit (w, x, y, z)");
  return make_pose({p.position[0], p.position[1], p.position[2]}, q);
}

checkout_status capture_scene(void* self, checkout_depth_frame* out) {
  return guard(self, [&] {
    if (!out) throw sdk::InvalidInput("capture_scene: out is NULL");
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    d.robot.capture(&d.frame);
    out->width = d.frame.k.width;
    out->height = d.frame.k.height;
    out->xyz = d.frame.xyz.data();
    out->intensity = d.frame.intensity.data();
    out->rgb = nullptr;
    out->intrinsics = {d.frame.k.fx, d.frame.k.fy, d.frame.k.cx, d.frame.k.cy};
    const Eigen::Quaterniond q(d.frame.camera_pose.linear());
    for (int k = 0; k < 3; ++k) out->camera_pose.position[k] = d.frame.camera_pose.translation()[k];
    out->camera_pose.orientation[0] = q.w();
    out->camera_pose.orientation[1] = q.x();
    out->camera_pose.orientation[2] = q.y();
    out->camera_pose.orientation[3] = q.z();
    out->stamp_ns = static_cast<uint64_t>(d.robot.sim_time() * 1e9);
    ++d.frames;
    d.report("capture_scene", t0);
    return CHECKOUT_OK;
  });
}

// After a motion, whether it returned or threw: items past the table's edges fall
// off it, and what left the table in the motion is logged (truth).
class AfterMotion {
 public:
  AfterMotion(SimRobot& robot, const char* op)
      : robot_(robot), op_(op), held_(robot.item_at_hand()) {}
  ~AfterMotion() { robot_.end_motion(op_, held_); }
  AfterMotion(const AfterMotion&) = delete;
  AfterMotion& operator=(const AfterMotion&) = delete;

 private:
  SimRobot& robot_;
  const char* op_;
  int held_;
};

checkout_status execute_grasp(void* self, const checkout_grasp* grasp,
                              checkout_grasp_outcome* out) {
  return guard(self, [&] {
    if (!grasp || !out) throw sdk::InvalidInput("execute_grasp: grasp or out is NULL");
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    GraspCommand cmd;
    cmd.pose = pose_of(grasp->pose);
    cmd.spread = grasp->spread;
    cmd.grasp_depth = grasp->grasp_depth;
    const AfterMotion after(d.robot, "execute_grasp");
    fill(out, d.robot.execute_grasp(cmd), d.robot);
    d.report("execute_grasp", t0);
    return CHECKOUT_OK;
  });
}

checkout_status lift(void* self, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    if (!out) throw sdk::InvalidInput("lift: out is NULL");
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    const AfterMotion after(d.robot, "lift");
    fill(out, d.robot.lift(), d.robot);
    d.report("lift", t0);
    return CHECKOUT_OK;
  });
}

checkout_status present(void* self, double wrist_angle, int32_t presentation,
                        checkout_color_image* image, checkout_grasp_outcome* held) {
  return guard(self, [&] {
    if (!image || !held) throw sdk::InvalidInput("present: image or held is NULL");
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    const AfterMotion after(d.robot, "present");
    fill(held, d.robot.present(wrist_angle, presentation, &d.image), d.robot);
    d.note_view(wrist_angle, presentation != CHECKOUT_PRESENT_UPRIGHT);
    image->width = d.image.width;
    image->height = d.image.height;
    image->stride = d.image.width * 3;
    image->format = CHECKOUT_PIXEL_RGB8;
    image->data = d.image.rgb.data();
    d.report("present", t0);
    return CHECKOUT_OK;
  });
}

checkout_status place_back(void* self, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    if (!out) throw sdk::InvalidInput("place_back: out is NULL");
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    const AfterMotion after(d.robot, "place_back");
    d.end_scan("place_back");
    fill(out, d.robot.place_back(), d.robot);
    d.report("place_back", t0);
    return CHECKOUT_OK;
  });
}

checkout_status push(void* self, const checkout_push* p) {
  return guard(self, [&] {
    if (!p) throw sdk::InvalidInput("push: push is NULL");
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    const AfterMotion after(d.robot, "push");
    d.robot.push({Eigen::Vector3d(p->start[0], p->start[1], p->start[2]),
                  Eigen::Vector3d(p->direction[0], p->direction[1], p->direction[2]), p->distance});
    d.report("push", t0);
    return CHECKOUT_OK;
  });
}

checkout_status set_grip_force(void* self, double newtons, double* applied_n) {
  return guard(self, [&] {
    if (!applied_n) throw sdk::InvalidInput("set_grip_force: applied_n is NULL");
    auto& d = self_as<Driver>(self);
    const AfterMotion after(d.robot, "set_grip_force");
    *applied_n = d.robot.hold_with(newtons);
    return CHECKOUT_OK;
  });
}

checkout_status drop_in_bag(void* self) {
  return guard(self, [&] {
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    const AfterMotion after(d.robot, "drop_in_bag");
    d.end_scan("drop_in_bag");
    d.robot.drop_in_bag();
    d.report("drop_in_bag", t0);
    return CHECKOUT_OK;
  });
}

checkout_status table_empty(void* self, int32_t* empty) {
  return guard(self, [&] {
    if (!empty) throw sdk::InvalidInput("table_empty: empty is NULL");
    auto& d = self_as<Driver>(self);
    if (d.robot.hides_truth()) {
      d.last_error = "table_empty: hidden (hide_truth); a robot sees the table in its depth frame";
      return CHECKOUT_ERR_UNSUPPORTED;
    }
    *empty = d.robot.table_empty() ? 1 : 0;
    return CHECKOUT_OK;
  });
}

checkout_status reset_scene(void* self, const char* scene_json) {
  return guard(self, [&] {
    auto& d = self_as<Driver>(self);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      d.robot.reset_scene(SceneSpec::parse(scene_json ? scene_json : "{}"));
      d.label_scans = nlohmann::json::array();
      d.scanning = false;
    } catch (const std::invalid_argument& e) {
      throw sdk::InvalidInput(e.what());
    }
    d.report("reset_scene", t0);
    return CHECKOUT_OK;
  });
}

checkout_status gripper_signals(void* self, checkout_gripper_signals* out) {
  return guard(self, [&] {
    if (!out) throw sdk::InvalidInput("gripper_signals: out is NULL");
    const GripperSignals& g = self_as<Driver>(self).robot.signals();
    *out = checkout_gripper_signals{};
    out->measured = CHECKOUT_SIGNAL_OPENING | CHECKOUT_SIGNAL_EFFORT | CHECKOUT_SIGNAL_PADS |
                    CHECKOUT_SIGNAL_WRIST;
    out->opening_m = g.opening;
    out->opening_min_m = g.opening_min;
    out->effort_n = g.effort;
    out->effort_min_n = g.effort_min;
    for (int k = 0; k < 2; ++k) {
      out->pad_force_n[k] = g.pad[k];
      out->pad_force_min_n[k] = g.pad_min[k];
    }
    for (int k = 0; k < 3; ++k) out->wrist_force_n[k] = g.wrist[k];
    out->wrist_force_max_n = g.wrist_max;
    out->motion_fault = g.motion_fault ? 1 : 0;
    sdk::copy_cstr(out->motion_fault_message, sizeof out->motion_fault_message,
                   g.motion_fault_message);
    return CHECKOUT_OK;
  });
}

const char* status_json(void* self) {
  auto& d = self_as<Driver>(self);
  try {
    nlohmann::json j = nlohmann::json::parse(d.robot.status_json());
    j["op_wall_ms"] = d.op_totals;
    if (!d.robot.hides_truth()) j["label_scans"] = d.label_scans;
    d.status = j.dump();
  } catch (const std::exception& e) {
    d.status = nlohmann::json{{"fault", std::string("status failed: ") + e.what()}}.dump();
  }
  return d.status.c_str();
}

void* create(const char* config, char* error, size_t capacity) {
  return sdk::create_guarded<Driver>(config, error, capacity);
}

const checkout_robot_driver_ops kOps = {
    capture_scene, execute_grasp, lift,        present,         place_back, drop_in_bag,
    table_empty,   reset_scene,   status_json, gripper_signals, push,       set_grip_force};

const checkout_plugin kPlugin = {CHECKOUT_ABI_MAJOR,
                                 CHECKOUT_ABI_MINOR,
                                 sizeof(checkout_plugin),
                                 CHECKOUT_KIND_ROBOT_DRIVER,
                                 "robot_sim",
                                 "0.1.0",
                                 create,
                                 sdk::destroy_instance,
                                 sdk::last_error_of,
                                 sdk::last_report_of,
                                 nullptr,
                                 nullptr,
                                 &kOps};

}  // namespace
}  // namespace checkout::robot_sim

extern "C" CHECKOUT_EXPORT const checkout_plugin* checkout_plugin_entry(uint32_t host_abi_major) {
  return host_abi_major == CHECKOUT_ABI_MAJOR ? &checkout::robot_sim::kPlugin : nullptr;
}
