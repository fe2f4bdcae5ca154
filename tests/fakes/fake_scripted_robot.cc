// A scripted robot, planner and reader for runner and API tests: real plugins
// behind the real C ABI, whose behaviour a test writes down as JSON. Built three
// times (FAKE_ROLE) into fake_robot, fake_planner and fake_reader.
//
// Driver config / reset_scene JSON:
//   {"delay_ms": 0, "items": [{"gtin": "05012345678900",
//       "grasps": ["missed", "held"],   // execute_grasp outcomes in order, then "held"
//       "lifts": ["slipped", "held"],   // lift outcomes in order, then "held"
//       "read_views": [3],              // views (flipped * 12 + wrist/30deg) showing the code;
//                                       // default [0, 1]: two neighbouring wrist views
//       "view_reads": {"2": [["04006381333931", "accepted", 1, "EAN-13"]]},
//                                       // what fake_reader reports in a view instead: GTIN-14,
//                                       // verdict (accepted|unconfirmed|conflict|bad_check),
//                                       // confirmations, symbology; a misread, a conflict
//       "readable_after_regrasps": 0,   // place-backs needed before it can read
//       "fault_on_grasp": 1,            // that many execute_grasp calls fault first
//       "spot": 0,                      // where it lies: patch column spot * 8 (8 cm apart)
//       "drop_faults": 0,               // drops that fault, the item falling back on the table
//       "next_after_place_back": false}]} // a place-back sends it behind the others
// The colour image is 64x8 grey; a readable view carries "GTIN:<14 digits>" in row 0,
// which fake_reader decodes; a view in "view_reads" carries "READS:<json>" in the
// whole buffer instead.
#include <algorithm>
#include <chrono>
#include <cmath>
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

struct Item {
  std::string gtin;
  std::deque<int32_t> grasps, lifts;
  std::vector<int> read_views;
  json view_reads = json::object();
  int readable_after_regrasps = 0;
  int regrasps = 0;
  int faults = 0;
  int spot = 0;
  int drop_faults = 0;
  bool next_after_place_back = false;
};

struct Robot : checkout::sdk::Instance {
  explicit Robot(const char* config) { load(json::parse(config)); }

  void load(const json& j) {
    delay_ms = j.value("delay_ms", 0);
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
      it.drop_faults = e.value("drop_faults", 0);
      it.next_after_place_back = e.value("next_after_place_back", false);
      if (it.spot < 0 || it.spot > 3) throw checkout::sdk::InvalidInput("fake_robot: spot must be 0..3");
      items.push_back(std::move(it));
    }
    held = false;
  }

  void pause() const {
    if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  }

  int delay_ms = 0;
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
    // One valid patch, where the item the robot will handle next lies, so the
    // fake planner grasps there.
    if (!r.items.empty()) {
      const uint32_t u0 = static_cast<uint32_t>(r.items.front().spot) * 8;
      for (uint32_t v = 8; v < 16; ++v)
        for (uint32_t u = u0; u < u0 + 3; ++u) {
          float* p = &r.xyz[(v * kW + u) * 3];
          p[0] = (u - 16.0f) * 0.01f;
          p[1] = (v - 12.0f) * 0.01f;
          p[2] = 1.0f;
        }
    }
    *out = checkout_depth_frame{};
    out->width = kW;
    out->height = kH;
    out->xyz = r.xyz.data();
    out->intrinsics = {30, 30, 16, 12};
    out->camera_pose.orientation[0] = 1;
    return CHECKOUT_OK;
  });
}

checkout_status execute_grasp(void* self, const checkout_grasp*, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (r.items.empty()) {
      fill_outcome(out, CHECKOUT_GRASP_MISSED, "nothing on the table");
      return CHECKOUT_OK;
    }
    Item& it = r.items.front();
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
    fill_outcome(out, res, "scripted");
    return CHECKOUT_OK;
  });
}

checkout_status lift(void* self, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    Item& it = r.items.front();
    int32_t res = CHECKOUT_GRASP_HELD;
    if (!it.lifts.empty()) {
      res = it.lifts.front();
      it.lifts.pop_front();
    }
    r.held = res == CHECKOUT_GRASP_HELD;
    fill_outcome(out, res, "scripted");
    return CHECKOUT_OK;
  });
}

checkout_status present(void* self, double wrist, int32_t flipped, checkout_color_image* img,
                        checkout_grasp_outcome* held) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (!r.held) throw checkout::sdk::InvalidInput("fake_robot: present with nothing in the hand");
    const Item& it = r.items.front();
    const int view = flipped * 12 + static_cast<int>(std::lround(wrist * 180.0 / M_PI / 30.0)) % 12;
    r.image.assign(64 * 8, 0);
    const std::string key = std::to_string(view);
    if (it.regrasps >= it.readable_after_regrasps && it.view_reads.contains(key)) {
      const std::string code = "READS:" + it.view_reads[key].dump();
      if (code.size() >= r.image.size()) throw checkout::sdk::InvalidInput("fake_robot: view_reads too long for the image");
      std::memcpy(r.image.data(), code.data(), code.size());
    } else if (it.regrasps >= it.readable_after_regrasps &&
               std::find(it.read_views.begin(), it.read_views.end(), view) != it.read_views.end()) {
      const std::string code = "GTIN:" + it.gtin;
      std::memcpy(r.image.data(), code.data(), std::min<size_t>(code.size(), 64));
    }
    *img = checkout_color_image{64, 8, 64, CHECKOUT_PIXEL_GRAY8, r.image.data()};
    fill_outcome(held, CHECKOUT_GRASP_HELD, "");
    return CHECKOUT_OK;
  });
}

checkout_status place_back(void* self, checkout_grasp_outcome* out) {
  return guard(self, [&] {
    auto& r = self_as<Robot>(self);
    r.pause();
    if (!r.items.empty()) {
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
    if (r.items.front().drop_faults > 0) {
      --r.items.front().drop_faults;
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

const char* status_json(void* self) {
  auto& r = self_as<Robot>(self);
  r.last_report = json{{"fault", nullptr}, {"items_on_table", r.items.size()}, {"held", r.held}}.dump();
  return r.last_report.c_str();
}

struct Planner : checkout::sdk::Instance {
  explicit Planner(const char*) {}
};

// Five grasps 5 cm apart at the first valid patch: distinct enough for the
// runner's "skip grasps that already failed" rule to move on.
checkout_status plan(void* self, const checkout_depth_frame* f, checkout_grasp* out, uint32_t cap, uint32_t* count) {
  return guard(self, [&] {
    if (f == nullptr || f->xyz == nullptr) throw checkout::sdk::InvalidInput("fake_planner: no frame");
    *count = 0;
    for (uint32_t i = 0; i < f->width * f->height; ++i) {
      if (!std::isfinite(f->xyz[i * 3 + 2])) continue;
      for (uint32_t k = 0; k < 5 && k < cap; ++k) {
        checkout_grasp g{};
        g.pose.position[0] = f->xyz[i * 3] + 0.05 * k;
        g.pose.position[1] = f->xyz[i * 3 + 1];
        g.pose.position[2] = f->xyz[i * 3 + 2];
        g.pose.orientation[0] = 1;
        g.approach[2] = 1;
        g.closing[0] = 1;
        g.spread = 0.05;
        g.score = 1.0 - 0.1 * k;
        g.collision_free = 1;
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
  explicit Reader(const char*) {}
};

checkout_status read(void* self, const checkout_color_image* img, checkout_barcode* out, uint32_t cap,
                     uint32_t* count) {
  return guard(self, [&] {
    *count = 0;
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

const checkout_robot_driver_ops kRobotOps = {capture_scene, execute_grasp, lift,        present,    place_back,
                                             drop_in_bag,   table_empty,   reset_scene, status_json};
const checkout_grasp_planner_ops kPlannerOps = {plan};
const checkout_barcode_reader_ops kReaderOps = {read};

checkout_plugin make() {
  checkout_plugin d{};
  d.abi_major = CHECKOUT_ABI_MAJOR;
  d.abi_minor = CHECKOUT_ABI_MINOR;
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
