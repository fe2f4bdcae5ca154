// A scripted robot, planner and reader for runner and API tests: real plugins
// behind the real C ABI, whose behaviour a test writes down as JSON. Built three
// times (FAKE_ROLE) into fake_robot, fake_planner and fake_reader.
//
// Driver config / reset_scene JSON:
//   {"delay_ms": 0, "items": [{"gtin": "05012345678900",
//       "grasps": ["missed", "held"],   // execute_grasp outcomes in order, then "held"
//       "lifts": ["slipped", "held"],   // lift outcomes in order, then "held"
//       "read_views": [3],              // views (presentation * 12 + wrist/30deg: 0-11 upright,
//                                       // 12-23 flipped, 24-35 tilted) showing the code;
//                                       // default [0, 1]: two neighbouring wrist views
//       "view_reads": {"2": [["04006381333931", "accepted", 1, "EAN-13"]]},
//                                       // what fake_reader reports in a view instead: GTIN-14,
//                                       // verdict (accepted|unconfirmed|conflict|bad_check),
//                                       // confirmations, symbology; a misread, a conflict
//       "readable_after_regrasps": 0,   // place-backs needed before it can read
//       "fault_on_grasp": 1,            // that many execute_grasp calls fault first
//       "spot": 0,                      // where it lies: patch column spot * 8 (8 cm apart)
//       "column": -1,                   //   ... or this first column (0..31): items touch
//       "drop_faults": 0,               // drops that fault, the item falling back on the table
//       "drop_lost": false,             //   ... or falling off it: gone, not bagged
//       "next_after_place_back": false,  // a place-back sends it behind the others
//       "falls_at_lift": false,          // the lift knocks it off the table: gone, not bagged
//       "knocked_off": false,            // a failed grasp of it knocks it off the table: gone
//       "neighbour_falls_at": "",        // "lift" | "present" | "drop_in_bag": while it is
//                                        //   lifted (the first present, its drop), the next
//                                        //   item leaves the table: gone
//       "patch_px": [3, 8],              // its patch, columns x rows (at most 5 wide to grasp)
//       "rolls_off_when_placed_back": false,  // placed back unread, it rolls off the table: gone
//       "hidden_by_spread": [0.05],      // a grasp of that spread (+-3 mm) covers the label:
//                                        //   no view reads while it is held so
//       "pushes_to_separate": 0,         // it touches a neighbour: its patch is 8 px wide, on
//                                        //   which fake_planner finds no grasp, until pushed
//                                        //   this many times (ABI 1.2 push)
//       "close_signals": [{...}],        // gripper signals (grasp_signals.h's JSON) reported
//       "lift_signals": [{...}],         //   after execute_grasp / lift / present, in order;
//       "present_signals": [{...}]}],    //   then signals that match the scripted outcome
//                                        //   (held after set_grip_force, ABI 1.4: the
//                                        //   effort is the force it holds with, at most 40 N)
//    "signals": false,          // ABI 1.1: report gripper signals and leave outcomes UNJUDGED
//    "camera_pose": "known",    // "unknown": identity pose, the table plane cannot be placed
//    "show_all_items": false,   // the frame shows every item's patch, not only the next one's
//    "grasp_picks_nearest": false}  // with show_all_items: a grasp takes the item whose patch
//                               //   centre is nearest its frame x (none within 4.5 cm: missed),
//                               //   not always the next one
// Misbehaviour (create config only, so that a restarted worker misbehaves again),
// for the isolation tests; in process it would take the test down with it:
//   {"misbehave": {"op": "execute_grasp", "how": "crash" | "hang" | "garbage"}}
// crash raises SIGSEGV, hang sleeps an hour, garbage answers what no plugin may:
// a grasp result of 77 with a non-UTF-8 message (motions), a 2^20 x 2^20 frame
// (capture_scene), an image of pixel format 9 (present), a grasp count over the
// capacity (plan), a barcode text that is not UTF-8 (read). "op" for fake_planner
// is "plan", for fake_reader "read".
// The depth frame looks down from 1 m above (0.6, 0, 0) of the base frame; the item
// to handle next is a 3x8 px patch 5 cm above the table (z = 0), the rest has no
// depth. fake_planner plans five grasps at the first row of a patch at most 5 px
// wide (none on a wider one: two items touching; none collision-free when another
// patch starts 1-2 px past its end, in its first row); the second is across the patch
// (closing y, spread 4 cm), the others along it (closing x, spread 5 cm), 5 cm
// apart along the frame's x; their positions are in the base frame (the frame's
// camera pose applied), the closing axes in the frame's. The
// colour image is 64x8 grey; a readable view carries "GTIN:<14 digits>" in row 0,
// which fake_reader decodes; a view in "view_reads" carries "READS:<json>" in the
// whole buffer instead.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "checkout/plugin.h"
#include "checkout/plugin_guard.h"

namespace {

using checkout::sdk::guard;
using checkout::sdk::self_as;
using nlohmann::json;

// FAKE_ABI_MINOR=0 builds the driver as an ABI 1.0 plugin (fake_robot_abi10): it
// knows nothing of gripper signals, and the host must not call past its ops;
// FAKE_ABI_MINOR=1 (fake_robot_abi11) has the signals but not push (ABI 1.2).
#ifndef FAKE_ABI_MINOR
#define FAKE_ABI_MINOR CHECKOUT_ABI_MINOR
#endif

#define ROLE_ROBOT 1
#define ROLE_PLANNER 2
#define ROLE_READER 3

void fill_outcome(checkout_grasp_outcome* o, int32_t r, const std::string& msg) {
  o->result = r;
  checkout::sdk::copy_cstr(o->message, sizeof o->message, msg);
}

int32_t parse_result(const std::string& s) {
  if (s == "held") return CHECKOUT_GRASP_HELD;
  if (s == "missed") return CHECKOUT_GRASP_MISSED;
  if (s == "slipped") return CHECKOUT_GRASP_SLIPPED;
  if (s == "two_items") return CHECKOUT_GRASP_TWO_ITEMS;
  if (s == "collision") return CHECKOUT_GRASP_COLLISION;
  throw checkout::sdk::InvalidInput("fake_robot: unknown outcome '" + s + "'");
}

// Signals a real gripper would report for a scripted outcome (held: closed on a
// 5 cm item, each pad pressing as hard as the fingers push, 40 N).
checkout_gripper_signals signals_for(int32_t result) {
  checkout_gripper_signals s{};
  s.measured = CHECKOUT_SIGNAL_OPENING | CHECKOUT_SIGNAL_EFFORT | CHECKOUT_SIGNAL_PADS |
               CHECKOUT_SIGNAL_WRIST;
  s.opening_m = s.opening_min_m = 0.05;
  s.effort_n = s.effort_min_n = 40;
  s.pad_force_n[0] = s.pad_force_n[1] = s.pad_force_min_n[0] = s.pad_force_min_n[1] = 40;
  s.wrist_force_n[2] = -2;
  s.wrist_force_max_n = 1;
  switch (result) {
    case CHECKOUT_GRASP_MISSED:
    case CHECKOUT_GRASP_SLIPPED:  // the fingers end at the closed stop, the pads free
      s.opening_m = s.opening_min_m = 0.001;
      for (int k = 0; k < 2; ++k) s.pad_force_n[k] = s.pad_force_min_n[k] = 0;
      break;
    case CHECKOUT_GRASP_TWO_ITEMS:
      s.opening_m = s.opening_min_m = 0.09;
      break;
    case CHECKOUT_GRASP_COLLISION:
      s.motion_fault = 1;
      checkout::sdk::copy_cstr(s.motion_fault_message, sizeof s.motion_fault_message,
                               "scripted contact on approach");
      break;
    default:
      break;
  }
  return s;
}

checkout_gripper_signals parse_signals(const json& j) {
  checkout_gripper_signals s{};
  auto pair = [&](const char* k, double* out, size_t n) {
    for (size_t i = 0; i < n; ++i) out[i] = j.at(k).at(i).get<double>();
  };
  if (j.contains("opening_m")) {
    s.measured |= CHECKOUT_SIGNAL_OPENING;
    s.opening_m = j.at("opening_m").get<double>();
    s.opening_min_m = j.value("opening_min_m", s.opening_m);
  }
  if (j.contains("effort_n")) {
    s.measured |= CHECKOUT_SIGNAL_EFFORT;
    s.effort_n = j.at("effort_n").get<double>();
    s.effort_min_n = j.value("effort_min_n", s.effort_n);
  }
  if (j.contains("pad_force_n")) {
    s.measured |= CHECKOUT_SIGNAL_PADS;
    pair("pad_force_n", s.pad_force_n, 2);
    if (j.contains("pad_force_min_n"))
      pair("pad_force_min_n", s.pad_force_min_n, 2);
    else
      for (int k = 0; k < 2; ++k) s.pad_force_min_n[k] = s.pad_force_n[k];
  }
  if (j.contains("wrist_force_n")) {
    s.measured |= CHECKOUT_SIGNAL_WRIST;
    pair("wrist_force_n", s.wrist_force_n, 3);
    s.wrist_force_max_n = j.value("wrist_force_max_n", 0.0);
  }
  if (j.contains("motion_fault")) {
    s.motion_fault = 1;
    checkout::sdk::copy_cstr(s.motion_fault_message, sizeof s.motion_fault_message,
                             j["motion_fault"].get<std::string>());
  }
  return s;
}

// What a fake does wrong, and in which operation.
struct Misbehave {
  std::string op, how;
  explicit Misbehave(const char* config) {
    const json j = json::parse(config);
    if (!j.contains("misbehave")) return;
    op = j["misbehave"].at("op").get<std::string>();
    how = j["misbehave"].at("how").get<std::string>();
    if (how != "crash" && how != "hang" && how != "garbage")
      throw checkout::sdk::InvalidInput("fake: misbehave.how must be crash, hang or garbage");
  }
  // Crashes or hangs when `now` is the op; true when the op must answer garbage.
  bool at(const char* now) const {
    if (op != now) return false;
    if (how == "crash") std::raise(SIGSEGV);
    if (how == "hang") std::this_thread::sleep_for(std::chrono::hours(1));
    return how == "garbage";
  }
};

// A grasp outcome no driver may send.
void garbage_outcome(checkout_grasp_outcome* o) {
  o->result = 77;
  static const char kBad[] = "\xff\xfe not UTF-8";
  std::memcpy(o->message, kBad, sizeof kBad);
}

struct Item {
  std::string gtin;
  std::deque<checkout_gripper_signals> close_signals, lift_signals, present_signals;
  bool falls_at_lift = false;
  bool knocked_off = false;
  std::string neighbour_falls_at;
  int patch_w = 3, patch_rows = 8;
  bool rolls_off_when_placed_back = false;
  std::deque<int32_t> grasps, lifts;
  std::vector<int> read_views;
  json view_reads = json::object();
  int readable_after_regrasps = 0;
  int regrasps = 0;
  int faults = 0;
  int spot = 0;
  int column = -1;  // the patch's first column; -1: spot * 8
  int first_column() const { return column >= 0 ? column : spot * 8; }
  int drop_faults = 0;
  bool drop_lost = false;
  bool next_after_place_back = false;
  std::vector<double> hidden_by_spread;
  int pushes_to_separate = 0;
};

struct Robot : checkout::sdk::Instance {
  explicit Robot(const char* config) : bad(config) { load(json::parse(config)); }
  Misbehave bad;

  void load(const json& j) {
    delay_ms = j.value("delay_ms", 0);
    report_signals = FAKE_ABI_MINOR >= 1 && j.value("signals", false);
    pose_known = j.value("camera_pose", std::string("known")) != "unknown";
    show_all = j.value("show_all_items", false);
    picks_nearest = j.value("grasp_picks_nearest", false);
    last_signals = signals_for(CHECKOUT_GRASP_HELD);
    last_signals.opening_m = last_signals.opening_min_m = 0.09;
    last_signals.pad_force_n[0] = last_signals.pad_force_n[1] = 0;
    last_signals.pad_force_min_n[0] = last_signals.pad_force_min_n[1] = 0;
    items.clear();
    for (const auto& e : j.value("items", json::array())) {
      Item it;
      it.gtin = e.at("gtin").get<std::string>();
      for (const auto& g : e.value("grasps", json::array())) it.grasps.push_back(parse_result(g.get<std::string>()));
      for (const auto& g : e.value("lifts", json::array())) it.lifts.push_back(parse_result(g.get<std::string>()));
      it.read_views = e.value("read_views", std::vector<int>{0, 1});
      it.view_reads = e.value("view_reads", json::object());
      if (!it.view_reads.is_object()) throw checkout::sdk::InvalidInput("fake_robot: view_reads must be an object");
      it.readable_after_regrasps = e.value("readable_after_regrasps", 0);
      it.faults = e.value("fault_on_grasp", 0);
      it.spot = e.value("spot", 0);
      it.column = e.value("column", -1);
      if (it.column < -1 || it.column > 31)
        throw checkout::sdk::InvalidInput("fake_robot: column must be 0..31");
      it.drop_faults = e.value("drop_faults", 0);
      it.drop_lost = e.value("drop_lost", false);
      it.next_after_place_back = e.value("next_after_place_back", false);
      it.falls_at_lift = e.value("falls_at_lift", false);
      it.knocked_off = e.value("knocked_off", false);
      it.neighbour_falls_at = e.value("neighbour_falls_at", std::string());
      const auto patch = e.value("patch_px", std::vector<int>{3, 8});
      if (patch.size() != 2 || patch[0] < 1 || patch[0] > 8 || patch[1] < 1 || patch[1] > 24)
        throw checkout::sdk::InvalidInput("fake_robot: patch_px must be [1..8, 1..24]");
      it.patch_w = patch[0];
      it.patch_rows = patch[1];
      it.rolls_off_when_placed_back = e.value("rolls_off_when_placed_back", false);
      it.hidden_by_spread = e.value("hidden_by_spread", std::vector<double>{});
      it.pushes_to_separate = e.value("pushes_to_separate", 0);
      for (const auto& g : e.value("close_signals", json::array()))
        it.close_signals.push_back(parse_signals(g));
      for (const auto& g : e.value("lift_signals", json::array()))
        it.lift_signals.push_back(parse_signals(g));
      for (const auto& g : e.value("present_signals", json::array()))
        it.present_signals.push_back(parse_signals(g));
      if (it.spot < 0 || it.spot > 3) throw checkout::sdk::InvalidInput("fake_robot: spot must be 0..3");
      items.push_back(std::move(it));
    }
    held = false;
  }

  // Moves the item whose patch centre lies nearest frame x `x` to the front (the
  // patch's column u is at x = (u - 16) cm); false when none is within 4.5 cm.
  bool pick_nearest(double x) {
    size_t k = 0;
    double best = 1e9;
    for (size_t i = 0; i < items.size(); ++i) {
      const double d =
          std::abs(x - (items[i].first_column() + (items[i].patch_w - 1) / 2.0 - 16.0) * 0.01);
      if (d < best) {
        best = d;
        k = i;
      }
    }
    if (best > 0.045) return false;
    Item picked = std::move(items[k]);
    items.erase(items.begin() + static_cast<std::ptrdiff_t>(k));
    items.push_front(std::move(picked));
    return true;
  }

  // The scripted neighbour of the item in hand leaves the table during `op`, once.
  void neighbour_falls(const char* op) {
    if (items.size() < 2 || items.front().neighbour_falls_at != op) return;
    items.front().neighbour_falls_at.clear();
    items.erase(items.begin() + 1);
  }

  void pause() const {
    if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  }

  // The next signals: scripted ones first, else those matching `result`.
  void next_signals(std::deque<checkout_gripper_signals>& script, int32_t result) {
    if (!script.empty()) {
      last_signals = script.front();
      script.pop_front();
    } else {
      last_signals = signals_for(result);
      if (hold_n > 0 && result == CHECKOUT_GRASP_HELD) {
        last_signals.effort_n = last_signals.effort_min_n = hold_n;
        for (int k = 0; k < 2; ++k)
          last_signals.pad_force_n[k] = last_signals.pad_force_min_n[k] = hold_n;
      }
    }
  }
  // ABI 1.1 drivers that report signals leave the verdict to the host.
  int32_t verdict(int32_t r) const { return report_signals ? CHECKOUT_GRASP_UNJUDGED : r; }

  int delay_ms = 0;
  bool report_signals = false, pose_known = true, show_all = false, picks_nearest = false;
  double grasp_spread = 0;  // of the last executed grasp
  int pushes = 0;
  double hold_n = 0;          // set_grip_force's, until the fingers open; 0: the grasp's 40 N
  std::vector<double> holds;  // every set_grip_force, for status_json
  checkout_gripper_signals last_signals{};
  std::deque<Item> items;
  bool held = false;
  std::vector<float> xyz;
  std::vector<uint8_t> image;
};

constexpr uint32_t kW = 32, kH = 24;

checkout_status capture_scene(void* self, checkout_depth_frame* out) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    r.xyz.assign(kW * kH * 3, std::nanf(""));
    if (r.bad.at("capture_scene")) {
      *out = checkout_depth_frame{};
      out->width = out->height = 1u << 20;
      out->xyz = r.xyz.data();
      out->camera_pose.orientation[0] = 1;
      return CHECKOUT_OK;
    }
    // One valid patch, where the item the robot will handle next lies, so the
    // fake planner grasps there (with show_all_items, one per item: the next one
    // must then lie left of the others, where the planner looks first).
    for (size_t i = 0; i < r.items.size() && (i == 0 || r.show_all); ++i) {
      const uint32_t u0 = static_cast<uint32_t>(r.items[i].first_column());
      const uint32_t wide = r.items[i].pushes_to_separate > 0 ? 8 : r.items[i].patch_w;
      const uint32_t rows = r.items[i].patch_rows, v0 = 12 - rows / 2;
      for (uint32_t v = v0; v < v0 + rows; ++v)
        for (uint32_t u = u0; u < std::min(u0 + wide, kW); ++u) {
          float* p = &r.xyz[(v * kW + u) * 3];
          p[0] = (u - 16.0f) * 0.01f;
          p[1] = (v - 12.0f) * 0.01f;
          p[2] = r.pose_known ? 0.95f : 1.0f;
        }
    }
    *out = checkout_depth_frame{};
    out->width = kW;
    out->height = kH;
    out->xyz = r.xyz.data();
    out->intrinsics = {30, 30, 16, 12};
    if (r.pose_known) {
      // 1 m above (0.6, 0, 0), looking down: optical x = -y, y = -x, z = -z of the base.
      out->camera_pose.position[0] = 0.6;
      out->camera_pose.position[2] = 1.0;
      out->camera_pose.orientation[1] = std::sqrt(0.5);
      out->camera_pose.orientation[2] = -std::sqrt(0.5);
    } else {
      out->camera_pose.orientation[0] = 1;
    }
    return CHECKOUT_OK;
  });
}

checkout_status execute_grasp(void* self, const checkout_grasp* g, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (r.bad.at("execute_grasp")) {
      garbage_outcome(out);
      return CHECKOUT_OK;
    }
    if (r.items.empty()) {
      r.last_signals = signals_for(CHECKOUT_GRASP_MISSED);
      fill_outcome(out, r.verdict(CHECKOUT_GRASP_MISSED), "nothing on the table");
      return CHECKOUT_OK;
    }
    // Back from the base frame to the frame's x (x_frame = -y_base when the pose
    // is known: capture_scene's camera looks down, its x along -y).
    if (r.picks_nearest &&
        !r.pick_nearest(r.pose_known ? -g->pose.position[1] : g->pose.position[0])) {
      r.last_signals = signals_for(CHECKOUT_GRASP_MISSED);
      fill_outcome(out, r.verdict(CHECKOUT_GRASP_MISSED), "no item under the grasp");
      return CHECKOUT_OK;
    }
    Item& it = r.items.front();
    r.grasp_spread = g->spread;
    r.hold_n = 0;
    if (it.faults > 0) {
      --it.faults;
      throw checkout::sdk::Fault("fake_robot: arm stopped (scripted fault)");
    }
    int32_t res = CHECKOUT_GRASP_HELD;
    if (!it.grasps.empty()) {
      res = it.grasps.front();
      it.grasps.pop_front();
    }
    r.held = res == CHECKOUT_GRASP_HELD;
    r.next_signals(it.close_signals, res);
    fill_outcome(out, r.verdict(res), "scripted");
    if (!r.held && it.knocked_off) r.items.pop_front();
    return CHECKOUT_OK;
  });
}

checkout_status lift(void* self, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (r.bad.at("lift")) {
      garbage_outcome(out);
      return CHECKOUT_OK;
    }
    Item& it = r.items.front();
    int32_t res = CHECKOUT_GRASP_HELD;
    if (!it.lifts.empty()) {
      res = it.lifts.front();
      it.lifts.pop_front();
    }
    r.next_signals(it.lift_signals, it.falls_at_lift ? CHECKOUT_GRASP_SLIPPED : res);
    if (it.falls_at_lift) {
      // Knocked off the table: out of every frame from now on, never bagged.
      r.items.pop_front();
      r.held = false;
      fill_outcome(out, r.verdict(CHECKOUT_GRASP_SLIPPED), "scripted: fell off the table");
      return CHECKOUT_OK;
    }
    r.held = res == CHECKOUT_GRASP_HELD;
    r.neighbour_falls("lift");
    fill_outcome(out, r.verdict(res), "scripted");
    return CHECKOUT_OK;
  });
}

checkout_status present(void* self, double wrist, int32_t presentation, checkout_color_image* img,
                        checkout_grasp_outcome* held) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (r.bad.at("present")) {
      r.image.assign(64 * 8, 0);
      *img = checkout_color_image{64, 8, 64, static_cast<checkout_pixel_format>(9), r.image.data()};
      fill_outcome(held, CHECKOUT_GRASP_HELD, "");
      return CHECKOUT_OK;
    }
    if (!r.held) throw checkout::sdk::InvalidInput("fake_robot: present with nothing in the hand");
    r.neighbour_falls("present");
    const Item& it = r.items.front();
    if (presentation < CHECKOUT_PRESENT_UPRIGHT || presentation > CHECKOUT_PRESENT_TILTED)
      throw checkout::sdk::InvalidInput("fake_robot: unknown presentation");
    const int view = presentation * 12 + static_cast<int>(std::lround(wrist * 180.0 / M_PI / 30.0)) % 12;
    r.image.assign(64 * 8, 0);
    const std::string key = std::to_string(view);
    const bool hidden = std::any_of(it.hidden_by_spread.begin(), it.hidden_by_spread.end(),
                                    [&](double s) { return std::abs(s - r.grasp_spread) <= 0.003; });
    if (hidden) {
      // The pads cover the label: nothing to read in any view.
    } else if (it.regrasps >= it.readable_after_regrasps && it.view_reads.contains(key)) {
      const std::string code = "READS:" + it.view_reads[key].dump();
      if (code.size() >= r.image.size()) throw checkout::sdk::InvalidInput("fake_robot: view_reads too long for the image");
      std::memcpy(r.image.data(), code.data(), code.size());
    } else if (it.regrasps >= it.readable_after_regrasps &&
               std::find(it.read_views.begin(), it.read_views.end(), view) != it.read_views.end()) {
      const std::string code = "GTIN:" + it.gtin;
      std::memcpy(r.image.data(), code.data(), std::min<size_t>(code.size(), 64));
    }
    *img = checkout_color_image{64, 8, 64, CHECKOUT_PIXEL_GRAY8, r.image.data()};
    r.next_signals(r.items.front().present_signals, CHECKOUT_GRASP_HELD);
    fill_outcome(held, r.verdict(CHECKOUT_GRASP_HELD), "");
    return CHECKOUT_OK;
  });
}

checkout_status place_back(void* self, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (!r.items.empty() && r.items.front().rolls_off_when_placed_back) {
      r.items.pop_front();
    } else if (!r.items.empty()) {
      ++r.items.front().regrasps;
      if (r.items.front().next_after_place_back) {
        r.items.push_back(std::move(r.items.front()));
        r.items.pop_front();
      }
    }
    r.held = false;
    fill_outcome(out, CHECKOUT_GRASP_HELD, "placed back, turned over");
    return CHECKOUT_OK;
  });
}

checkout_status drop_in_bag(void* self) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (!r.held || r.items.empty()) throw checkout::sdk::InvalidInput("fake_robot: drop with nothing in the hand");
    r.held = false;
    r.neighbour_falls("drop_in_bag");
    if (r.items.front().drop_faults > 0) {
      --r.items.front().drop_faults;
      if (r.items.front().drop_lost) r.items.pop_front();
      throw checkout::sdk::Fault("fake_robot: scripted slip on the way to the bag");
    }
    r.items.pop_front();
    r.held = false;
    return CHECKOUT_OK;
  });
}

checkout_status table_empty(void* self, int32_t* empty) {
  return guard(self, [&] {
    *empty = self_as<Robot>(self).items.empty() ? 1 : 0;
    return CHECKOUT_OK;
  });
}

checkout_status reset_scene(void* self, const char* scene) {
  return guard(self, [&] {
    self_as<Robot>(self).load(json::parse(scene));
    return CHECKOUT_OK;
  });
}

checkout_status push(void* self, const checkout_push* p) {
#if FAKE_ABI_MINOR < 2
  // Not in an ABI 1.0 or 1.1 plugin's ops table (see gripper_signals).
  (void)self;
  (void)p;
  std::abort();
#endif
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (r.held) throw checkout::sdk::InvalidInput("fake_robot: push with an item in the hand");
    if (!(p->distance > 0) || std::abs(std::hypot(p->direction[0], p->direction[1]) - 1) > 1e-6 ||
        p->direction[2] != 0)
      throw checkout::sdk::InvalidInput("fake_robot: push needs a horizontal unit direction and a distance > 0");
    ++r.pushes;
    if (!r.items.empty() && r.items.front().pushes_to_separate > 0) --r.items.front().pushes_to_separate;
    r.last_signals = signals_for(CHECKOUT_GRASP_MISSED);
    return CHECKOUT_OK;
  });
}

checkout_status set_grip_force(void* self, double newtons, double* applied_n) {
#if FAKE_ABI_MINOR < 4
  // Not in an older plugin's ops table (see gripper_signals).
  (void)self;
  (void)newtons;
  (void)applied_n;
  std::abort();
#endif
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    if (!applied_n || !std::isfinite(newtons) || !(newtons > 0))
      throw checkout::sdk::InvalidInput(
          "fake_robot: set_grip_force needs a force > 0 and applied_n");
    r.hold_n = std::min(newtons, 40.0);
    r.holds.push_back(r.hold_n);
    *applied_n = r.hold_n;
    return CHECKOUT_OK;
  });
}

checkout_status gripper_signals(void* self, checkout_gripper_signals* out) {
#if FAKE_ABI_MINOR < 1
  // An ABI 1.0 plugin has no such operation: a host that calls it reads past the
  // end of the 1.0 ops table. Dying loudly makes that a failed test.
  (void)self;
  (void)out;
  std::abort();
#endif
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    // A driver without the sensors measures nothing: the host then uses its verdicts.
    *out = r.report_signals ? r.last_signals : checkout_gripper_signals{};
    return CHECKOUT_OK;
  });
}

const char* status_json(void* self) {
  auto& r = self_as<Robot>(self);
  r.last_report = json{
      {"fault", nullptr},
      {"items_on_table", r.items.size()},
      {"held", r.held},
      {"pushes", r.pushes},
      {"holds_n",
       r.holds}}.dump();
  return r.last_report.c_str();
}

struct Planner : checkout::sdk::Instance {
  explicit Planner(const char* config) : bad(config) {}
  Misbehave bad;
};

// `p` (camera frame) in the base frame of `pose` (quaternion w, x, y, z).
void to_base(const checkout_pose& pose, const double p[3], double out[3]) {
  const double w = pose.orientation[0], x = pose.orientation[1], y = pose.orientation[2],
               z = pose.orientation[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (int a = 0; a < 3; ++a)
    out[a] = pose.position[a] + r[a][0] * p[0] + r[a][1] * p[1] + r[a][2] * p[2];
}

// Five grasps 5 cm apart at the first valid patch: distinct enough for the
// runner's "skip grasps that already failed" rule to move on.
checkout_status plan(void* self, const checkout_depth_frame* f, checkout_grasp* out, uint32_t cap, uint32_t* count) {
  return guard(self, [&] {
    if (f == nullptr || f->xyz == nullptr) throw checkout::sdk::InvalidInput("fake_planner: no frame");
    *count = 0;
    if (self_as<Planner>(self).bad.at("plan")) {
      *count = cap + 1000;
      return CHECKOUT_OK;
    }
    for (uint32_t i = 0; i < f->width * f->height; ++i) {
      if (!std::isfinite(f->xyz[i * 3 + 2])) continue;
      uint32_t run = 0;
      while (i % f->width + run < f->width && std::isfinite(f->xyz[(i + run) * 3 + 2])) ++run;
      if (run > 5) break;  // wider than the hand opens: items touching
      // A neighbour's patch 1-2 px past this one's end, in its row: a finger
      // would land on it.
      bool crowded = false;
      for (uint32_t gap = 1; gap <= 2; ++gap) {
        const uint32_t u = i % f->width + run + gap;
        if (u < f->width && std::isfinite(f->xyz[(i + run + gap) * 3 + 2])) crowded = true;
      }
      for (uint32_t k = 0; k < 5 && k < cap; ++k) {
        checkout_grasp g{};
        // In the robot's base frame, as a planner answers: the frame's point
        // turned by its camera pose (the identity when the pose is unknown).
        const double p[3] = {f->xyz[i * 3] + 0.05 * k, f->xyz[i * 3 + 1], f->xyz[i * 3 + 2]};
        to_base(f->camera_pose, p, g.pose.position);
        g.pose.orientation[0] = 1;
        g.approach[2] = 1;
        g.closing[k == 1 ? 1 : 0] = 1;
        g.spread = k == 1 ? 0.04 : 0.05;
        g.score = 1.0 - 0.1 * k;
        g.collision_free = crowded ? 0 : 1;
        g.contact_px[0][0] = i % f->width;
        g.contact_px[0][1] = i / f->width;
        g.contact_px[1][0] = i % f->width + 2;
        g.contact_px[1][1] = i / f->width;
        out[(*count)++] = g;
      }
      break;
    }
    return CHECKOUT_OK;
  });
}

struct Reader : checkout::sdk::Instance {
  explicit Reader(const char* config) : bad(config) {}
  Misbehave bad;
};

checkout_status read(void* self, const checkout_color_image* img, checkout_barcode* out, uint32_t cap,
                     uint32_t* count) {
  return guard(self, [&] {
    *count = 0;
    if (self_as<Reader>(self).bad.at("read")) {
      if (cap == 0) return CHECKOUT_ERR_CAPACITY;
      out[0] = checkout_barcode{};
      std::memcpy(out[0].text, "\xc3\x28", 2);
      *count = 1;
      return CHECKOUT_OK;
    }
    const std::string all(reinterpret_cast<const char*>(img->data), img->width * img->height);
    if (all.rfind("READS:", 0) == 0) {
      const json reads = json::parse(all.substr(6, all.find('\0') - 6));
      for (const auto& e : reads) {
        if (*count >= cap) return CHECKOUT_ERR_CAPACITY;
        checkout_barcode b{};
        const std::string gtin = e.at(0).get<std::string>(), verdict = e.at(1).get<std::string>();
        checkout::sdk::copy_cstr(b.gtin14, sizeof b.gtin14, gtin);
        checkout::sdk::copy_cstr(b.text, sizeof b.text, gtin.substr(1));
        checkout::sdk::copy_cstr(b.symbology, sizeof b.symbology, e.size() > 3 ? e.at(3).get<std::string>() : "EAN-13");
        b.verdict = verdict == "accepted"      ? CHECKOUT_READ_ACCEPTED
                    : verdict == "unconfirmed" ? CHECKOUT_READ_UNCONFIRMED
                    : verdict == "conflict"    ? CHECKOUT_READ_CONFLICT
                                               : CHECKOUT_READ_BAD_CHECK;
        b.confirmations = e.at(2).get<int>();
        b.corners[1][0] = b.corners[2][0] = 40;
        b.corners[2][1] = b.corners[3][1] = 8;
        out[(*count)++] = b;
      }
      return CHECKOUT_OK;
    }
    const std::string row(reinterpret_cast<const char*>(img->data), std::min<uint32_t>(img->width, 64));
    if (row.rfind("GTIN:", 0) != 0 || cap == 0) return CHECKOUT_OK;
    checkout_barcode b{};
    const std::string gtin = row.substr(5, 14);
    checkout::sdk::copy_cstr(b.gtin14, sizeof b.gtin14, gtin);
    checkout::sdk::copy_cstr(b.text, sizeof b.text, gtin.substr(1));
    checkout::sdk::copy_cstr(b.symbology, sizeof b.symbology, "EAN-13");
    b.corners[1][0] = b.corners[2][0] = 40;
    b.corners[2][1] = b.corners[3][1] = 8;
    b.verdict = CHECKOUT_READ_ACCEPTED;
    b.confirmations = 2;
    out[(*count)++] = b;
    return CHECKOUT_OK;
  });
}

const checkout_robot_driver_ops kRobotOps = {
    capture_scene, execute_grasp, lift,        present,         place_back, drop_in_bag,
    table_empty,   reset_scene,   status_json, gripper_signals, push,       set_grip_force};
const checkout_grasp_planner_ops kPlannerOps = {plan};
const checkout_barcode_reader_ops kReaderOps = {read};

checkout_plugin make() {
  checkout_plugin d{};
  d.abi_major = CHECKOUT_ABI_MAJOR;
  d.abi_minor = FAKE_ABI_MINOR;
  d.struct_size = sizeof(checkout_plugin);
  d.name = FAKE_NAME;
  d.version = "0.0.0";
  d.destroy = checkout::sdk::destroy_instance;
  d.last_error = checkout::sdk::last_error_of;
  d.last_report = checkout::sdk::last_report_of;
#if FAKE_ROLE == ROLE_ROBOT
  d.kind = CHECKOUT_KIND_ROBOT_DRIVER;
  d.create = checkout::sdk::create_guarded<Robot>;
  d.robot_driver = &kRobotOps;
#elif FAKE_ROLE == ROLE_PLANNER
  d.kind = CHECKOUT_KIND_GRASP_PLANNER;
  d.create = checkout::sdk::create_guarded<Planner>;
  d.grasp_planner = &kPlannerOps;
#else
  d.kind = CHECKOUT_KIND_BARCODE_READER;
  d.create = checkout::sdk::create_guarded<Reader>;
  d.barcode_reader = &kReaderOps;
#endif
  return d;
}

const checkout_plugin kDescriptor = make();

}  // namespace

extern "C" CHECKOUT_EXPORT const checkout_plugin* checkout_plugin_entry(uint32_t) { return &kDescriptor; }
