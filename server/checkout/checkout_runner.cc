#include "checkout/checkout_runner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "checkout/artifacts.h"
#include "checkout/checkout_run.h"
#include "checkout/grasp_faces.h"
#include "checkout/grasp_signals.h"
#include "checkout/scan_evidence.h"
#include "checkout/scan_loop.h"
#include "checkout/set_aside.h"
#include "checkout/table_check.h"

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

const char* result_name(int32_t r) {
  switch (r) {
    case CHECKOUT_GRASP_HELD:
      return "held";
    case CHECKOUT_GRASP_MISSED:
      return "missed";
    case CHECKOUT_GRASP_SLIPPED:
      return "slipped";
    case CHECKOUT_GRASP_TWO_ITEMS:
      return "two_items";
    case CHECKOUT_GRASP_COLLISION:
      return "collision";
    default:
      return "unknown";
  }
}

std::string numbered(const char* stem, int n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s-%04d.png", stem, n);
  return buf;
}

namespace {

json grasp_json(const checkout_grasp& g) {
  return {{"position", {g.pose.position[0], g.pose.position[1], g.pose.position[2]}},
          {"orientation",
           {g.pose.orientation[0], g.pose.orientation[1], g.pose.orientation[2],
            g.pose.orientation[3]}},
          {"spread", g.spread},
          {"score", g.score},
          {"collision_free", g.collision_free != 0},
          {"contact_px",
           {{g.contact_px[0][0], g.contact_px[0][1]}, {g.contact_px[1][0], g.contact_px[1][1]}}}};
}

// The outline with a point nearest the grasp's centre, within 3 cm; null if none.
const TableBlob* blob_under(const std::vector<TableBlob>& blobs, const checkout_grasp& g) {
  const TableBlob* out = nullptr;
  double best = 0.03 * 0.03;
  for (const TableBlob& b : blobs)
    for (const auto& p : b.points) {
      const double dx = p[0] - g.pose.position[0], dy = p[1] - g.pose.position[1];
      if (dx * dx + dy * dy < best) {
        best = dx * dx + dy * dy;
        out = &b;
      }
    }
  return out;
}

}  // namespace

RunResult CheckoutRunner::Run::go() {
  j().state(id_, "executing");
  while (true) {
    if (auto end = at_safe_point(false)) return *end;
    if (result_.items >= r_.config_.max_items) {
      if (auto end = needs_person("too_many_items",
                                  "more than " + std::to_string(r_.config_.max_items) +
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

std::optional<RunResult> CheckoutRunner::Run::handle(const Trouble& t) {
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

bool CheckoutRunner::Run::set_aside(const Trouble& t, const std::string& why) {
  if (set_aside_.size() >= cfg().max_set_aside || !last_spot_) return false;
  const SetAsideItem item{(*last_spot_)[0], (*last_spot_)[1],
                          set_aside_radius(current_face_, cfg().same_item_radius_m), t.kind, why};
  set_aside_.add(item);
  j().failure(id_, t.kind, why + ": set aside [" + t.message + "]", false);
  j().event(id_, "item.set_aside", to_json(item));
  reset_item_counters();
  return true;
}

std::optional<RunResult> CheckoutRunner::Run::needs_person(const std::string& kind,
                                                           const std::string& reason) {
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

std::optional<RunResult> CheckoutRunner::Run::at_safe_point(bool holding) {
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

RunResult CheckoutRunner::Run::finish(const std::string& state, const std::string& reason) {
  j().state(id_, state, reason);
  result_.state = state;
  result_.reason = reason;
  return result_;
}

void CheckoutRunner::Run::reset_item_counters() {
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
  squeezed_before_ = false;
}

void CheckoutRunner::Run::note_spot(const checkout_grasp& g) {
  const std::array<double, 2> spot{g.pose.position[0], g.pose.position[1]};
  if (last_spot_ && std::hypot(spot[0] - (*last_spot_)[0], spot[1] - (*last_spot_)[1]) >
                        cfg().same_item_radius_m) {
    grasp_failures_ = 0;
    regrasps_ = 0;
    tried_faces_.clear();
    unread_weight_n_ = 0;
    squeezed_before_ = false;
  }
  last_spot_ = spot;
  ++attempts_since_bagged_;
}

bool CheckoutRunner::Run::near_last(const checkout_grasp& g) const {
  return last_spot_ &&
         std::hypot(g.pose.position[0] - (*last_spot_)[0], g.pose.position[1] - (*last_spot_)[1]) <=
             cfg().same_item_radius_m;
}

bool CheckoutRunner::Run::tried_before(const FacePair& f) const {
  for (const FacePair& t : tried_faces_)
    if (same_face_pair(t, f, cfg().face_pair_tolerance_m)) return true;
  return false;
}

bool CheckoutRunner::Run::push_apart(const std::vector<TableBlob>& blobs, const TableBlob* target) {
  if (!driver().has_push() || pushes_ >= cfg().push.max_pushes) return false;
  const std::optional<PushPlan> plan =
      plan_push(blobs, cfg().table_check, cfg().push, pushes_, target);
  if (!plan) return false;
  ++pushes_;
  driver().push(plan->push);
  json e{{"push", pushes_}, {"plan", plan->why}};
  if (const auto s = signals()) e["signals"] = signals_json(*s);
  j().event(id_, "scene.pushed", e);
  return true;
}

bool CheckoutRunner::Run::is_tabu(const checkout_grasp& g) const {
  for (const auto& t : tabu_) {
    const double dx = g.pose.position[0] - t[0], dy = g.pose.position[1] - t[1],
                 dz = g.pose.position[2] - t[2];
    if (std::sqrt(dx * dx + dy * dy + dz * dz) < cfg().tabu_radius_m) return true;
  }
  return false;
}

std::optional<Trouble> CheckoutRunner::Run::table_clear_now(const TableCheck& tc,
                                                            bool& table_clear) {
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

std::optional<Trouble> CheckoutRunner::Run::one_item(bool& table_clear) {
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
    write_artifact(artifact_folder(cfg().artifacts_root, id_), name,
                   render_grasp_overlay(frame, grasps, chosen));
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
      planned["prefer"] = {{"why", chosen == end ? "near an end of this unread item"
                                                 : "a face pair not yet tried on this unread item"},
                           {"passed_over", chosen - best},
                           {"tried", tried}};
    }
  }
  planned["timing"] = json::parse(r_.plugins_.planner.last_report(), nullptr, false);
  j().event(id_, "grasp.planned", planned);
  if (chosen < 0 && on_set_aside > 0)
    return Trouble{"set_aside", "every grasp found lies on an item set aside"};
  if (chosen < 0) {
    ++empty_plans_;
    std::string why =
        grasps.empty() ? "the planner found no grasp" : "every grasp found had already failed";
    if (tc.pose_known && !tc.clear && push_apart(blobs)) {
      why += "; pushed the items apart (push " + std::to_string(pushes_) + ")";
      // What the pushed items' spots were is gone with the push.
      tabu_.clear();
    }
    return Trouble{"no_grasp", why};
  }
  // A grasp the planner itself saw colliding, the best there is: on the work seeds
  // (session 15's final build, single 1-2 x 50, clutter 1-4 x 6) 3 of 19 such
  // attempts held, against 530 of 545 collision-free ones; a collision can knock a
  // neighbour off the table. The items under it are pushed apart first, within the
  // pushes' bound; after that the grasp is still tried.
  if (grasps[chosen].collision_free == 0 && tc.pose_known && !tc.clear) {
    if (const TableBlob* under = blob_under(blobs, grasps[chosen]);
        under && push_apart(blobs, under)) {
      tabu_.clear();
      return Trouble{"no_grasp",
                     "every grasp found collides with a neighbour; pushed the items "
                     "apart (push " +
                         std::to_string(pushes_) + ")"};
    }
  }
  empty_plans_ = 0;
  const checkout_grasp& g = grasps[chosen];
  note_spot(g);
  current_face_ = faces[chosen];
  lost_.before_grasp(blobs, g);

  const int items_before = result_.items;
  charged_pack_m_.reset();
  std::optional<Trouble> t;
  try {
    t = grasp_lift_scan(g);
  } catch (const host::RobotDriverInterface::DriverFault&) {
    // A robot fault mid-attempt, as the grip lost on the way to the bag: what
    // fell where, the next frame says (robot_sim evaluation seed, session 15,
    // very-cluttered #1: a soda bottle that fell from the hand knocked a duct tape
    // roll off the table, and the checkout ended "completed").
    lost_.after_attempt("dropped");
    throw;
  }
  // Whatever left the table in this attempt (the item slipping, a neighbour
  // knocked off), the next frame says.
  const bool bagged = result_.items > items_before;
  const std::string how = bagged ? "bagged" : t ? t->kind : "";
  lost_.after_attempt(how, bagged ? charged_pack_m_ : std::nullopt);
  return t;
}

void CheckoutRunner::Run::recount(const TableCheck& tc, const std::vector<TableBlob>& blobs) {
  json recount;
  lost_.recount(tc.pose_known, blobs, &recount);
  if (!recount.is_null()) j().event(id_, "table.recount", recount);
}

CheckoutRunner::CheckoutRunner(Journal& journal, RunnerPlugins plugins, RunnerConfig config)
    : journal_(journal), plugins_(plugins), config_(std::move(config)) {}

RunResult CheckoutRunner::run(const std::string& checkout_id, RunControl& control) {
  Run run(*this, checkout_id, control);
  return run.go();
}

}  // namespace checkout::runner
