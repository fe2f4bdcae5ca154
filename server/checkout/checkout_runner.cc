#include "checkout/checkout_runner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <map>
#include <set>
#include <vector>

#include "checkout/artifacts.h"
#include "checkout/grasp_faces.h"
#include "checkout/grasp_signals.h"
#include "checkout/table_check.h"
#include "checkout/scan_evidence.h"
#include "checkout/scan_loop.h"
#include "checkout/set_aside.h"

namespace checkout::runner {

using nlohmann::json;

void RunControl::request_cancel() {
  std::lock_guard l(mu_);
  cancel_ = true;
  cv_.notify_all();
}
void RunControl::request_shutdown() {
  std::lock_guard l(mu_);
  shutdown_ = true;
  cv_.notify_all();
}
void RunControl::resume() {
  std::lock_guard l(mu_);
  resume_ = true;
  cv_.notify_all();
}
bool RunControl::cancel_requested() const {
  std::lock_guard l(mu_);
  return cancel_;
}
bool RunControl::shutdown_requested() const {
  std::lock_guard l(mu_);
  return shutdown_;
}
RunControl::Wake RunControl::wait_for_person() {
  std::unique_lock l(mu_);
  cv_.wait(l, [&] { return cancel_ || shutdown_ || resume_; });
  if (shutdown_) return Wake::shutdown;
  if (cancel_) return Wake::canceled;
  resume_ = false;
  return Wake::resumed;
}

namespace {

const char* result_name(int32_t r) {
  switch (r) {
    case CHECKOUT_GRASP_HELD: return "held";
    case CHECKOUT_GRASP_MISSED: return "missed";
    case CHECKOUT_GRASP_SLIPPED: return "slipped";
    case CHECKOUT_GRASP_TWO_ITEMS: return "two_items";
    case CHECKOUT_GRASP_COLLISION: return "collision";
    default: return "unknown";
  }
}

json grasp_json(const checkout_grasp& g) {
  return {{"position", {g.pose.position[0], g.pose.position[1], g.pose.position[2]}},
          {"orientation", {g.pose.orientation[0], g.pose.orientation[1], g.pose.orientation[2], g.pose.orientation[3]}},
          {"spread", g.spread},
          {"score", g.score},
          {"collision_free", g.collision_free != 0},
          {"contact_px", {{g.contact_px[0][0], g.contact_px[0][1]}, {g.contact_px[1][0], g.contact_px[1][1]}}}};
}

std::string attention_kind(const ScanDecision& d) {
  return d.reason.rfind("unknown item", 0) == 0 ? "unknown_item" : "conflicting_barcodes";
}

std::string numbered(const char* stem, int n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s-%04d.png", stem, n);
  return buf;
}

// Ways an item's handling ends other than "bagged"; each maps to a failure kind.
struct Trouble {
  std::string kind;
  std::string message;
};

}  // namespace

// State of one run: counters, the item in hand, and the steps as methods.
class CheckoutRunner::Run {
 public:
  Run(CheckoutRunner& r, const std::string& id, RunControl& control) : r_(r), id_(id), control_(control) {}

  RunResult go() {
    j().state(id_, "executing");
    while (true) {
      if (auto end = at_safe_point(false)) return *end;
      if (result_.items >= r_.config_.max_items) {
        if (auto end = needs_person("too_many_items", "more than " + std::to_string(r_.config_.max_items) +
                                                          " items: is something on the table that is not for sale?"))
          return *end;
        continue;
      }
      std::optional<Trouble> trouble;
      try {
        bool done = false;
        trouble = one_item(done);
        if (stop_) return *stop_;
        if (done && set_aside_.empty()) return finish("completed", "");
        if (done)
          trouble = Trouble{"item_fell", "the table is clear, but " + set_aside_.summary() +
                                             ": they are not on it"};
      } catch (const host::RobotDriverInterface::DriverFault& e) {
        trouble = Trouble{"driver_fault", e.what()};
        ++faults_;
      } catch (const host::PluginError& e) {
        trouble = Trouble{"plugin_error", e.what()};
        ++faults_;
      }
      if (!trouble) continue;
      if (auto end = handle(*trouble)) return *end;
    }
  }

 private:
  Journal& j() { return r_.journal_; }
  const RunnerConfig& cfg() const { return r_.config_; }
  host::RobotDriverInterface& driver() { return r_.plugins_.driver; }

  // Records the trouble, and when its bound is used up asks for a person.
  std::optional<RunResult> handle(const Trouble& t) {
    std::string why;
    bool items_own_bound = false;  // used up on this item alone: it can be set aside
    if (t.kind == "set_aside")
      why = "nothing left to grasp but the items set aside";
    else if (t.kind == "item_fell")
      why = "an item is unaccounted for: look at the table, the floor and the bag";
    else if (faults_ > cfg().max_driver_faults)
      why = "driver or plugin failed " + std::to_string(faults_) + " times: " + t.message;
    else if (grasp_failures_ >= cfg().max_grasp_failures) {
      why = std::to_string(grasp_failures_) + " grasps failed on this item (last: " + t.kind + ")";
      items_own_bound = true;
    } else if (empty_plans_ > cfg().max_empty_plans)
      why = "no grasp found on a table that is not empty" +
            (pushes_ > 0 ? " (after " + std::to_string(pushes_) + " pushes to separate the items)"
                         : std::string());
    else if (regrasps_ > cfg().max_regrasps) {
      why = "no barcode read after " + std::to_string(regrasps_ - 1) + " regrasps";
      items_own_bound = true;
    } else if (attempts_since_bagged_ >= cfg().max_attempts_without_progress)
      why = std::to_string(attempts_since_bagged_) + " grasp attempts without bagging an item";
    if (why.empty()) {
      j().failure(id_, t.kind, t.message, false);
      return std::nullopt;
    }
    if (items_own_bound && set_aside(t, why)) return std::nullopt;
    // A person called for something else also hears what the recounts suspect.
    if (const auto& s = lost_.suspicion(); s && t.kind != "item_fell") why += "; also " + *s;
    if (!set_aside_.empty() && t.kind != "item_fell") why += "; " + set_aside_.summary();
    return needs_person(t.kind, why + " [" + t.message + "]");
  }

  // Leaves the item whose own bound `why` used up on the table, where it was last
  // grasped, and goes on with the others; false when max_set_aside are already.
  bool set_aside(const Trouble& t, const std::string& why) {
    if (set_aside_.size() >= cfg().max_set_aside || !last_spot_) return false;
    const SetAsideItem item{(*last_spot_)[0], (*last_spot_)[1],
                            set_aside_radius(current_face_, cfg().same_item_radius_m), t.kind, why};
    set_aside_.add(item);
    j().failure(id_, t.kind, why + ": set aside [" + t.message + "]", false);
    j().event(id_, "item.set_aside", to_json(item));
    reset_item_counters();
    return true;
  }

  std::optional<RunResult> needs_person(const std::string& kind, const std::string& reason) {
    j().failure(id_, kind, reason, true);
    j().state(id_, "needs_attention", reason);
    if (!cfg().wait_on_needs_attention) {
      result_.state = "needs_attention";
      result_.reason = reason;
      return result_;
    }
    switch (control_.wait_for_person()) {
      case RunControl::Wake::resumed:
        reset_item_counters();
        set_aside_.clear();
        // A person has seen to the table: what was missing is accounted for.
        unbagged_since_seen_ = false;
        lost_.clear();
        j().state(id_, "executing", "resumed by a person");
        return std::nullopt;
      case RunControl::Wake::canceled:
        j().state(id_, "canceling");
        return finish("canceled", "canceled while waiting for a person");
      case RunControl::Wake::shutdown:
        return finish("aborted", "checkoutd shut down while waiting for a person");
    }
    return std::nullopt;
  }

  // Nothing in the hand: cancel and shutdown are honoured here.
  std::optional<RunResult> at_safe_point(bool holding) {
    const bool shutdown = control_.shutdown_requested();
    if (!shutdown && !control_.cancel_requested()) return std::nullopt;
    if (holding) {
      try {
        driver().place_back();
        j().event(id_, "item.placed_back", {{"why", shutdown ? "shutdown" : "cancel"}});
      } catch (const host::PluginError& e) {
        j().failure(id_, "driver_fault", std::string("placing the item back: ") + e.what(), false);
      }
    }
    if (shutdown) return finish("aborted", "checkoutd shut down");
    return finish("canceled", "canceled on request");
  }

  RunResult finish(const std::string& state, const std::string& reason) {
    j().state(id_, state, reason);
    result_.state = state;
    result_.reason = reason;
    return result_;
  }

  void reset_item_counters() {
    grasp_failures_ = 0;
    regrasps_ = 0;
    faults_ = 0;
    empty_plans_ = 0;
    tabu_.clear();
    last_spot_.reset();
    attempts_since_bagged_ = 0;
    tried_faces_.clear();
    unread_weight_n_ = 0;
    pushes_ = 0;
  }

  // Per-item bounds follow the item, as far as its place tells: a grasp away from
  // the last attempt's spot is on another item.
  void note_spot(const checkout_grasp& g) {
    const std::array<double, 2> spot{g.pose.position[0], g.pose.position[1]};
    if (last_spot_ &&
        std::hypot(spot[0] - (*last_spot_)[0], spot[1] - (*last_spot_)[1]) > cfg().same_item_radius_m) {
      grasp_failures_ = 0;
      regrasps_ = 0;
      tried_faces_.clear();
      unread_weight_n_ = 0;
    }
    last_spot_ = spot;
    ++attempts_since_bagged_;
  }

  // A grasp near the last attempt's spot, i.e. on the same item as far as its place tells.
  bool near_last(const checkout_grasp& g) const {
    return last_spot_ && std::hypot(g.pose.position[0] - (*last_spot_)[0],
                                    g.pose.position[1] - (*last_spot_)[1]) <= cfg().same_item_radius_m;
  }

  // A grasp on the item whose label no view read, across a face pair already tried.
  bool tried_before(const FacePair& f) const {
    for (const FacePair& t : tried_faces_)
      if (same_face_pair(t, f, cfg().face_pair_tolerance_m)) return true;
    return false;
  }

  // Nothing graspable on a table that is not empty: push the largest outline's end
  // aside, within the bound, when the driver can. Returns true when it pushed.
  bool push_apart(const std::vector<TableBlob>& blobs) {
    if (!driver().has_push() || pushes_ >= cfg().push.max_pushes) return false;
    const std::optional<PushPlan> plan = plan_push(blobs, cfg().table_check, cfg().push, pushes_);
    if (!plan) return false;
    ++pushes_;
    driver().push(plan->push);
    json e{{"push", pushes_}, {"plan", plan->why}};
    if (const auto s = signals()) e["signals"] = signals_json(*s);
    j().event(id_, "scene.pushed", e);
    return true;
  }

  bool is_tabu(const checkout_grasp& g) const {
    for (const auto& t : tabu_) {
      const double dx = g.pose.position[0] - t[0], dy = g.pose.position[1] - t[1], dz = g.pose.position[2] - t[2];
      if (std::sqrt(dx * dx + dy * dy + dz * dz) < cfg().tabu_radius_m) return true;
    }
    return false;
  }

  // "Table clear" from the frame alone. With a known camera pose: nothing rises
  // above the table. An item the last frame showed that was not bagged since and
  // is gone now fell somewhere (off the table, to the floor): a person must look.
  // With an unknown pose: the planner found nothing max_empty_plans times in a row.
  std::optional<Trouble> table_clear_now(const TableCheck& tc, bool& table_clear) {
    if (!tc.pose_known || !tc.clear) return std::nullopt;
    if (const auto why = lost_.unaccounted_when_clear()) {
      j().event(id_, "table.clear", {{"by", "depth_frame"}, {"expected_items", true}});
      return Trouble{"item_fell", *why};
    }
    if (unbagged_since_seen_) {
      j().event(id_, "table.clear", {{"by", "depth_frame"}, {"expected_items", true}});
      return Trouble{"item_fell",
                     "an item fell: the table is clear, but what the last frame showed was not "
                     "bagged (last: " +
                         last_trouble_ + ")"};
    }
    j().event(id_, "table.clear", {{"by", "depth_frame"}, {"expected_items", false}});
    table_clear = true;
    return std::nullopt;
  }

  // One pass: capture, plan, grasp, lift, scan, bag. Returns the trouble, if any.
  std::optional<Trouble> one_item(bool& table_clear) {
    const checkout_depth_frame frame = driver().capture_scene();
    std::vector<TableBlob> blobs;
    const TableCheck tc = check_table(frame, cfg().table_check, &blobs);
    j().event(id_, "scene.captured",
              {{"width", frame.width},
               {"height", frame.height},
               {"table", tc.pose_known ? json{{"clear", tc.clear},
                                              {"blobs", tc.blobs},
                                              {"raised_px", tc.raised_px},
                                              {"max_height_m", tc.max_height_m}}
                                       : json{{"camera_pose", "unknown"}}}});
    // Recounted first: the frame after a bag may be clear because a neighbour left.
    recount(tc, blobs);
    if (auto t = table_clear_now(tc, table_clear); t || table_clear) return t;
    if (tc.pose_known) unbagged_since_seen_ = true;
    std::vector<checkout_grasp> grasps = r_.plugins_.planner.plan(frame, cfg().plan_top_n);
    // The best grasp not already failed. When it is on an item no view read
    // (near the last attempt) across a face pair tried on it, the best grasp on
    // that item across another pair; else still the best (the place-back turned
    // the item, so the same grasp may show other faces). The preference never
    // moves to a lower-ranked grasp elsewhere: that would restart the item's bounds.
    // One exception: with no untried pair on the item, or the best grasp elsewhere,
    // a grasp on it near one end of its long axis when suits_an_end_regrasp (the
    // pads held a thin item's middle, where a tube's label runs; robot_sim's label
    // truth on a tube / glue / cream catalogue: a pad on the label after 5 of 12
    // grasps near an end, 42 of 82 in the middle). Taken over a better grasp on
    // another item, since in clutter the next best is mostly elsewhere.
    int chosen = -1, best = -1, end = -1;
    std::vector<FacePair> faces;
    for (const checkout_grasp& g : grasps) faces.push_back(face_pair_of(g, frame, blobs));
    int on_set_aside = 0;  // grasps passed over as on an item set aside
    for (size_t i = 0; i < grasps.size(); ++i) {
      if (is_tabu(grasps[i])) continue;
      if (set_aside_.covers(grasps[i].pose.position[0], grasps[i].pose.position[1])) {
        ++on_set_aside;
        continue;
      }
      if (best < 0) best = static_cast<int>(i);
      const bool near = near_last(grasps[i]);
      // An alternative the planner saw colliding is no better than the hidden label:
      // on work seed 2, 2 of 4 preferred grasps were not collision-free and collided.
      const bool clear = grasps[i].collision_free != 0 || grasps[best].collision_free == 0;
      if (tried_faces_.empty() || (near && clear && !tried_before(faces[i])) ||
          (!near && best == static_cast<int>(i))) {
        chosen = static_cast<int>(i);
        break;
      }
    }
    for (size_t i = 0; i < grasps.size() && !tried_faces_.empty() && end < 0 && best >= 0; ++i) {
      if (is_tabu(grasps[i]) || !near_last(grasps[i]) ||
          set_aside_.covers(grasps[i].pose.position[0], grasps[i].pose.position[1]))
        continue;
      const bool clear = grasps[i].collision_free != 0 || grasps[best].collision_free == 0;
      if (clear && suits_an_end_regrasp(faces[i], tried_faces_.back(), unread_weight_n_))
        end = static_cast<int>(i);
    }
    if (end >= 0 && (chosen < 0 || !near_last(grasps[chosen]))) chosen = end;
    if (chosen < 0) chosen = best;
    if (!tc.pose_known) {
      nothing_planned_ = grasps.empty() ? nothing_planned_ + 1 : 0;
      if (nothing_planned_ >= std::max(1, cfg().max_empty_plans)) {
        j().event(id_, "table.clear",
                  {{"by", "planner"},
                   {"why",
                    "camera pose unknown, so the table plane is unknown: the planner found "
                    "no grasp in " +
                        std::to_string(nothing_planned_) + " frames in a row"}});
        table_clear = true;
        return std::nullopt;
      }
    }
    ++result_.grasp_attempts;
    json planned{{"attempt", result_.grasp_attempts}, {"count", grasps.size()}};
    if (!cfg().artifacts_root.empty()) {
      const std::string name = numbered("grasp", result_.grasp_attempts);
      write_artifact(artifact_folder(cfg().artifacts_root, id_), name, render_grasp_overlay(frame, grasps, chosen));
      planned["artifact"] = name;
    }
    if (!tried_faces_.empty()) {
      // What the choice on an unread item had to choose from: which grasps were on
      // it, failed before, collision-free, and where along the item they lay.
      json options = json::array();
      for (size_t i = 0; i < grasps.size(); ++i)
        options.push_back({{"near", near_last(grasps[i])},
                           {"tabu", is_tabu(grasps[i])},
                           {"collision_free", grasps[i].collision_free != 0},
                           {"face_pair", to_json(faces[i])}});
      planned["options"] = options;
    }
    if (chosen >= 0) {
      planned["grasp"] = grasp_json(grasps[chosen]);
      planned["face_pair"] = to_json(faces[chosen]);
      if (chosen != best) {
        json tried = json::array();
        for (const FacePair& t : tried_faces_) tried.push_back(to_json(t));
        planned["prefer"] = {
            {"why", chosen == end ? "near an end of this unread item"
                                  : "a face pair not yet tried on this unread item"},
            {"passed_over", chosen - best},
            {"tried", tried}};
      }
    }
    planned["timing"] = json::parse(r_.plugins_.planner.last_report(), nullptr, false);
    j().event(id_, "grasp.planned", planned);
    if (chosen < 0 && on_set_aside > 0) return Trouble{"set_aside", "every grasp found lies on an item set aside"};
    if (chosen < 0) {
      ++empty_plans_;
      std::string why = grasps.empty() ? "the planner found no grasp" : "every grasp found had already failed";
      if (tc.pose_known && !tc.clear && push_apart(blobs)) {
        why += "; pushed the items apart (push " + std::to_string(pushes_) + ")";
        // What the pushed items' spots were is gone with the push.
        tabu_.clear();
      }
      return Trouble{"no_grasp", why};
    }
    empty_plans_ = 0;
    const checkout_grasp& g = grasps[chosen];
    note_spot(g);
    current_face_ = faces[chosen];
    lost_.before_grasp(blobs, g);

    const int items_before = result_.items;
    std::optional<Trouble> t = grasp_lift_scan(g);
    // Whatever left the table in this attempt (the item slipping, a neighbour
    // knocked off), the next frame says.
    lost_.after_attempt(result_.items > items_before ? "bagged" : t ? t->kind : "");
    return t;
  }

  std::optional<Trouble> grasp_lift_scan(const checkout_grasp& g) {
    const Judged closed = judge_close(driver().execute_grasp(g), g);
    j().event(id_, "grasp.executed", closed.event);
    if (closed.result != CHECKOUT_GRASP_HELD) return grasp_failed(g, closed);
    const Judged lifted = judge_hold(driver().lift());
    j().event(id_, "item.lifted", lifted.event);
    if (lifted.result != CHECKOUT_GRASP_HELD) {
      if (lifted.result == CHECKOUT_GRASP_TWO_ITEMS || lifted.in_hand)
        put_down("lifted: " + std::string(result_name(lifted.result)));
      return grasp_failed(g, lifted);
    }
    return scan_and_bag();
  }

  void recount(const TableCheck& tc, const std::vector<TableBlob>& blobs) {
    json recount;
    lost_.recount(tc.pose_known, blobs, &recount);
    if (!recount.is_null()) j().event(id_, "table.recount", recount);
  }

  // A verdict on the grasp: from the gripper's signals when the driver reports
  // them (ABI 1.1), else the driver's own verdict (an ABI 1.0 driver). The event
  // carries only what the verdict came from, never the driver's prose, which a
  // simulator may write from its true state.
  struct Judged {
    int32_t result = CHECKOUT_GRASP_HELD;
    std::string message;
    json event;
    bool in_hand = false;  // a pad is still pressed after a failed hold
  };

  Judged from_driver(const checkout_grasp_outcome& o) {
    if (o.result == CHECKOUT_GRASP_UNJUDGED)
      throw host::PluginError(driver().plugin_name() +
                              ": leaves the grasp unjudged but reports no gripper signals");
    return {o.result,
            o.message[0] ? o.message : result_name(o.result),
            {{"result", result_name(o.result)}, {"message", o.message}, {"by", "driver"}},
            false};
  }

  std::optional<checkout_gripper_signals> signals() {
    if (!driver().has_gripper_signals()) return std::nullopt;
    const checkout_gripper_signals s = driver().gripper_signals();
    if (!can_judge(s)) return std::nullopt;
    return s;
  }

  Judged judge_close(const checkout_grasp_outcome& o, const checkout_grasp& g) {
    const auto s = signals();
    closed_ = s;
    if (!s) return from_driver(o);
    const GraspVerdict v = judge_closed(*s, g.spread, cfg().signals);
    return {v.result,
            v.reason,
            {{"result", result_name(v.result)}, {"why", v.reason}, {"signals", signals_json(*s)}},
            false};
  }

  Judged judge_hold(const checkout_grasp_outcome& o) {
    const auto s = signals();
    if (!s || !closed_) return from_driver(o);
    const GraspVerdict v = judge_holding(*s, *closed_, cfg().signals);
    return {v.result,
            v.reason,
            {{"result", result_name(v.result)}, {"why", v.reason}, {"signals", signals_json(*s)}},
            v.result != CHECKOUT_GRASP_HELD && something_in_hand(*s, cfg().signals)};
  }

  // Something may still be in the hand after a failed hold: set it down where it
  // was picked up rather than carry it along.
  void put_down(const std::string& why) {
    const checkout_grasp_outcome put = driver().place_back();
    json e{{"why", why}};
    if (!driver().has_gripper_signals()) e["message"] = put.message;
    j().event(id_, "item.placed_back", e);
  }

  std::optional<Trouble> grasp_failed(const checkout_grasp& g, const Judged& o) {
    ++grasp_failures_;
    tabu_.push_back({g.pose.position[0], g.pose.position[1], g.pose.position[2]});
    last_trouble_ = result_name(o.result);
    return Trouble{result_name(o.result), o.message};
  }

  // Wrist sweep, then the flip and another sweep, until the evidence across
  // views decides (scan_evidence.h): charge, needs_attention, or not found. With
  // read_while_moving, view k is read on another thread while the wrist turns to
  // view k + 1; its evidence still comes first, and a slip in that turn means the
  // item is no longer there to charge.
  std::optional<Trouble> scan_and_bag() {
    ScanRecord scan([this](const std::string& g) { return j().ledger().product(g).has_value(); },
                    cfg().artifacts_root.empty() ? 0.0 : cfg().unread_view_scale);
    ReadAhead ahead(r_.plugins_.reader);
    const auto collect = [&] {
      if (ahead.pending()) j().event(id_, "scan.view", scan.add(ahead.wait()));
    };
    std::vector<ViewPlace> places;
    for (int flipped = 0; flipped <= (cfg().flip ? 1 : 0); ++flipped) {
      const int step = std::clamp(flipped ? cfg().flip_step_deg : cfg().wrist_step_deg, 1, 360);
      for (int deg = 0; deg < 360; deg += step)
        places.push_back({static_cast<int>(places.size()), deg, flipped != 0});
    }
    for (const ViewPlace& p : places) {
      if (scan.decided()) break;
      if (control_.cancel_requested() || control_.shutdown_requested()) {
        // The view in flight may still decide the item, as it would have before
        // the wrist moved on.
        collect();
        if (scan.decided()) break;
        if (auto end = at_safe_point(true)) {
          stop_ = end;
          return std::nullopt;
        }
      }
      checkout_grasp_outcome held{};
      checkout_color_image img{};
      try {
        img = driver().present(p.wrist_deg * M_PI / 180.0, p.flipped, &held);
      } catch (...) {
        // The view before still goes on record, as it did before this present;
        // the driver's error is the one that counts, not the reader's.
        try {
          collect();
        } catch (const host::PluginError&) {
        }
        throw;
      }
      const Judged h = judge_hold(held);
      collect();
      if (h.result != CHECKOUT_GRASP_HELD) {
        json e = h.event;
        if (scan.decided() && scan.decided()->action == ScanAction::kCharge)
          e["not_charged"] = "view " + std::to_string(scan.decided()->view) + " read " + scan.decided()->gtin14 +
                             ", but the item left the hand before the bag";
        j().event(id_, "item.slipped", e);
        // The image is not used: the driver's buffer dies with the next call.
        if (h.in_hand) put_down("slipped while presenting");
        ++grasp_failures_;
        last_trouble_ = "slipped";
        if (scan.decided() && scan.decided()->action == ScanAction::kNeedsAttention) {
          stop_ = needs_person(attention_kind(*scan.decided()), scan.decided()->reason);
          return std::nullopt;
        }
        return Trouble{"slipped", "lost the item while presenting it: " + h.message};
      }
      // The view before decided: this one was presented ahead and is not read.
      if (scan.decided()) break;
      ahead.start(img, p);
      if (!cfg().read_while_moving) collect();
    }
    collect();
    const ScanDecision decided = scan.finish();
    if (decided.action == ScanAction::kNeedsAttention) {
      // Never a choice between readings, never an unconfirmed unknown item:
      // the item goes back on the table and a person decides.
      put_down(decided.reason);
      stop_ = needs_person(attention_kind(decided), decided.reason);
      return std::nullopt;
    }
    if (decided.action != ScanAction::kCharge) {
      // The pads hid the label: the next grasp of this item takes other faces.
      tried_faces_.push_back(current_face_);
      // Its weight, for the lever of a grasp off its middle (suits_an_end_regrasp).
      if (const auto s = signals(); s && (s->measured & CHECKOUT_SIGNAL_WRIST))
        unread_weight_n_ =
            std::hypot(s->wrist_force_n[0], s->wrist_force_n[1], s->wrist_force_n[2]);
      ++regrasps_;
      ++result_.regrasps;
      const checkout_grasp_outcome put = driver().place_back();
      json e{{"why", "no barcode read"}, {"regrasp", regrasps_}};
      if (!driver().has_gripper_signals()) e["message"] = put.message;
      if (!scan.view_pngs().empty()) {
        const auto folder = artifact_folder(cfg().artifacts_root, id_);
        json names = json::array();
        for (const auto& [v, png] : scan.view_pngs()) {
          char name[64];
          std::snprintf(name, sizeof name, "view-%04d-%02d.png", result_.grasp_attempts, v);
          if (write_artifact(folder, name, png)) names.push_back(name);
        }
        e["views"] = names;
      }
      j().event(id_, "item.placed_back", e);
      last_trouble_ = "placed back";
      return Trouble{"barcode_not_found", decided.reason + " in " + std::to_string(scan.views_read()) + " views"};
    }
    const Found found = scan.charged();
    const int64_t line = record_item(found);
    try {
      driver().drop_in_bag();
    } catch (const host::RobotDriverInterface::DriverFault&) {
      // Sold but not in the bag (it slipped on the way): take the line back, so
      // that reading it again when it is picked up does not charge it twice.
      void_item(found, line);
      last_trouble_ = "lost on the way to the bag";
      throw;
    }
    j().event(id_, "item.bagged", {{"line_no", line}});
    unbagged_since_seen_ = false;
    reset_item_counters();
    return std::nullopt;
  }

  // @returns the line number the ledger gave the item.
  int64_t record_item(const Found& f) {
    ledger::LineItemInput li = line_of(f);
    li.details = {{"view", f.view}, {"confirmations", f.read.confirmations}};
    if (!cfg().artifacts_root.empty()) {
      const std::string name = numbered("barcode", ++barcode_crops_);
      write_artifact(artifact_folder(cfg().artifacts_root, id_), name, f.crop_png);
      li.details["artifact"] = name;
    }
    const ledger::Event e = j().item(id_, li);
    ++result_.items;
    lost_.charged(li.gtin14);
    return e.payload.at("line_no").get<int64_t>();
  }

  void void_item(const Found& f, int64_t line) {
    ledger::LineItemInput li = line_of(f);
    li.voids_line = line;
    li.details = {{"why", "not in the bag"}};
    j().item(id_, li);
    --result_.items;
    lost_.lost_on_the_way(li.gtin14, li.name ? *li.name + " (GTIN " + li.gtin14 + ")" : "GTIN " + li.gtin14);
  }

  ledger::LineItemInput line_of(const Found& f) {
    ledger::LineItemInput li;
    li.gtin14 = f.read.gtin14;
    li.symbology = f.read.symbology;
    li.raw_text = f.read.text;
    if (auto p = j().ledger().product(li.gtin14)) {
      li.name = p->name;
      li.price_cents = p->price_cents;
    }
    return li;
  }

 public:
  std::optional<RunResult> stop_;  // set when a scan hit a cancel or shutdown

 private:
  CheckoutRunner& r_;
  const std::string& id_;
  RunControl& control_;
  RunResult result_;
  int grasp_failures_ = 0, regrasps_ = 0, faults_ = 0, empty_plans_ = 0;
  std::vector<std::array<double, 3>> tabu_;
  std::optional<std::array<double, 2>> last_spot_;
  int barcode_crops_ = 0;
  int attempts_since_bagged_ = 0;
  // A frame showed something on the table and nothing was bagged since.
  bool unbagged_since_seen_ = false;
  LostItems lost_{cfg().fell};  // items out of the hand other than into the bag
  SetAside set_aside_;          // items given up on, left on the table for a person
  std::string last_trouble_ = "none";
  int nothing_planned_ = 0;  // frames in a row with no grasp at all (pose unknown)
  std::vector<FacePair> tried_faces_;  // face pairs of this item grasped with no read
  double unread_weight_n_ = 0;         // the wrist force holding it at its last unread scan
  FacePair current_face_;              // of the grasp in hand
  int pushes_ = 0;                     // pushes since the last bagged item
  std::optional<checkout_gripper_signals> closed_;  // signals when the grasp closed
};

CheckoutRunner::CheckoutRunner(Journal& journal, RunnerPlugins plugins, RunnerConfig config)
    : journal_(journal), plugins_(plugins), config_(std::move(config)) {}

RunResult CheckoutRunner::run(const std::string& checkout_id, RunControl& control) {
  Run run(*this, checkout_id, control);
  return run.go();
}

}  // namespace checkout::runner
