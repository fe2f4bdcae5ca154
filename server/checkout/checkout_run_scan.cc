// CheckoutRunner::Run's hands: grasp, lift, the scan's views, the bag, and the
// ledger lines they charge (checkout_run.h).
#include "checkout/checkout_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "checkout/artifacts.h"
#include "checkout/grasp_signals.h"
#include "checkout/scan_evidence.h"
#include "checkout/scan_loop.h"

namespace checkout::runner {

using nlohmann::json;

namespace {

std::string attention_kind(const ScanDecision& d) {
  return d.reason.rfind("unknown item", 0) == 0 ? "unknown_item" : "conflicting_barcodes";
}

}  // namespace

std::optional<Trouble> CheckoutRunner::Run::grasp_lift_scan(const checkout_grasp& g) {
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
  hold_by_weight();
  // Asked again: a hold by weight has just changed what the fingers push.
  if (auto t = set_down_if_squeezed(g, "lift", signals())) return t;
  return scan_and_bag(g);
}

CheckoutRunner::Run::Judged CheckoutRunner::Run::from_driver(const checkout_grasp_outcome& o) {
  if (o.result == CHECKOUT_GRASP_UNJUDGED)
    throw host::PluginError(driver().plugin_name() +
                            ": leaves the grasp unjudged but reports no gripper signals");
  return {o.result,
          o.message[0] ? o.message : result_name(o.result),
          {{"result", result_name(o.result)}, {"message", o.message}, {"by", "driver"}},
          false,
          std::nullopt};
}

std::optional<checkout_gripper_signals> CheckoutRunner::Run::signals() {
  if (!driver().has_gripper_signals()) return std::nullopt;
  const checkout_gripper_signals s = driver().gripper_signals();
  if (!can_judge(s)) return std::nullopt;
  return s;
}

CheckoutRunner::Run::Judged CheckoutRunner::Run::judge_close(const checkout_grasp_outcome& o,
                                                             const checkout_grasp& g) {
  const auto s = signals();
  closed_ = s;
  if (!s) return from_driver(o);
  const GraspVerdict v = judge_closed(*s, g.spread, cfg().signals);
  return {v.result,
          v.reason,
          {{"result", result_name(v.result)}, {"why", v.reason}, {"signals", signals_json(*s)}},
          false,
          s};
}

CheckoutRunner::Run::Judged CheckoutRunner::Run::judge_hold(const checkout_grasp_outcome& o) {
  const auto s = signals();
  if (!s || !closed_) return from_driver(o);
  const GraspVerdict v = judge_holding(*s, *closed_, cfg().signals);
  return {v.result,
          v.reason,
          {{"result", result_name(v.result)}, {"why", v.reason}, {"signals", signals_json(*s)}},
          v.result != CHECKOUT_GRASP_HELD && something_in_hand(*s, cfg().signals),
          s};
}

void CheckoutRunner::Run::hold_by_weight() {
  // Off (the default) and never squeezed: not even the signals are asked for.
  const bool gentle = squeezed_before_ && cfg().signals.squeeze_pad_fraction > 0;
  if ((cfg().signals.hold_safety <= 0 && !gentle) || !closed_ || !driver().has_set_grip_force())
    return;
  const auto s = signals();
  const double want = !s       ? 0
                      : gentle ? squeezed_hold_force_n(*s, cfg().signals)
                               : hold_force_n(*s, cfg().signals);
  if (want <= 0 || (gentle && want >= closed_->effort_n)) return;
  const double applied = driver().set_grip_force(want);
  // The effort the slip rule expects from now on (judge_holding).
  closed_->effort_n = applied;
  json e{{"weight_n", -s->wrist_force_n[2]}, {"wanted_n", want}, {"force_n", applied}};
  if (gentle) e["why"] = "squeezed out of a grasp before";
  j().event(id_, "item.grip", e);
}

std::optional<Trouble> CheckoutRunner::Run::set_down_if_squeezed(
    const checkout_grasp& g, const std::string& after,
    const std::optional<checkout_gripper_signals>& s) {
  if (!s || !squeezed_out(*s, cfg().signals)) return std::nullopt;
  char why[160];
  std::snprintf(why, sizeof why,
                "squeezed out of the hand after the %s: the pads pressed %.1f N against the "
                "fingers' %.1f N",
                after.c_str(), (s->pad_force_n[0] + s->pad_force_n[1]) / 2, s->effort_n);
  j().event(id_, "item.squeezed", {{"after", after}, {"signals", signals_json(*s)}});
  // Set down before it slides out, rather than dropped from the camera's height
  // where it may land off the table; the next grasp is another one.
  put_down(why);
  squeezed_before_ = true;
  ++grasp_failures_;
  tabu_.push_back({g.pose.position[0], g.pose.position[1], g.pose.position[2]});
  last_trouble_ = "squeezed out";
  return Trouble{"squeezed_out", why};
}

void CheckoutRunner::Run::put_down(const std::string& why) {
  const checkout_grasp_outcome put = driver().place_back();
  json e{{"why", why}};
  if (!driver().has_gripper_signals()) e["message"] = put.message;
  j().event(id_, "item.placed_back", e);
}

std::optional<Trouble> CheckoutRunner::Run::grasp_failed(const checkout_grasp& g, const Judged& o) {
  ++grasp_failures_;
  tabu_.push_back({g.pose.position[0], g.pose.position[1], g.pose.position[2]});
  last_trouble_ = result_name(o.result);
  return Trouble{result_name(o.result), o.message};
}

std::optional<Trouble> CheckoutRunner::Run::scan_and_bag(const checkout_grasp& g) {
  ScanRecord scan(
      [this](const std::string& gtin) { return j().ledger().product(gtin).has_value(); },
      cfg().artifacts_root.empty() ? 0.0 : cfg().unread_view_scale);
  ReadAhead ahead(r_.plugins_.reader);
  const auto collect = [&] {
    if (ahead.pending()) j().event(id_, "scan.view", scan.add(ahead.wait()));
  };
  // Upright, then flipped, then tilted (ABI 1.3 drivers), each sweep at its step.
  struct Sweep {
    int32_t presentation;
    int step_deg;
    bool on;
  };
  const Sweep sweeps[] = {{CHECKOUT_PRESENT_UPRIGHT, cfg().wrist_step_deg, true},
                          {CHECKOUT_PRESENT_FLIPPED, cfg().flip_step_deg, cfg().flip},
                          {CHECKOUT_PRESENT_TILTED, cfg().tilt_step_deg,
                           cfg().tilt && driver().has_tilted_present()}};
  std::vector<ViewPlace> places;
  for (const Sweep& s : sweeps)
    for (int deg = 0; s.on && deg < 360; deg += std::clamp(s.step_deg, 1, 360))
      places.push_back({static_cast<int>(places.size()), deg, s.presentation});
  const auto confirm_beside = [&](const ViewPlace& lone) {
    int step = 360;
    for (const Sweep& s : sweeps)
      if (s.presentation == lone.presentation) step = std::clamp(s.step_deg, 1, 360);
    for (int k = 0; k < cfg().confirm_views; ++k) {
      const int turn = (k % 2 == 0 ? 1 : -1) * std::max(1, step / 2) * (k / 2 + 1);
      places.push_back({static_cast<int>(places.size()),
                        ((lone.wrist_deg + turn) % 360 + 360) % 360, lone.presentation});
    }
  };
  for (size_t i = 0; i < places.size(); ++i) {
    const ViewPlace p = places[i];  // a copy: confirm_beside() grows places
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
      img = driver().present(p.wrist_deg * M_PI / 180.0, p.presentation, &held);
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
        e["not_charged"] = "view " + std::to_string(scan.decided()->view) + " read " +
                           scan.decided()->gtin14 + ", but the item left the hand before the bag";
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
    // Squeezed out before the views decided (every view before this one is
    // read by now): set down now, not after the views left. This view's image
    // is not read.
    if (auto t = set_down_if_squeezed(g, "view " + std::to_string(p.view), h.signals)) return t;
    ahead.start(img, p);
    if (!cfg().read_while_moving) collect();
    // The planned views are done and one of them read a label that none other
    // confirmed: views beside it before the item goes back unread.
    if (i + 1 == places.size() && !scan.confirming() && cfg().confirm_views > 0) {
      collect();
      if (scan.decided()) break;
      if (const auto lone = scan.lone_sighting()) {
        scan.begin_confirming();
        confirm_beside(*lone);
      }
    }
  }
  collect();
  const ScanDecision decided = scan.finish();
  if (decided.action == ScanAction::kNeedsAttention) {
    // Never a choice between readings, never an unconfirmed unknown item:
    // the item goes back on the table and a person decides, after the others
    // are bagged when it can be set aside.
    put_down(decided.reason);
    const Trouble t{attention_kind(decided), decided.reason};
    if (!set_aside(t, decided.reason)) stop_ = needs_person(t.kind, t.message);
    return std::nullopt;
  }
  if (decided.action != ScanAction::kCharge) {
    // The pads hid the label: the next grasp of this item takes other faces.
    tried_faces_.push_back(current_face_);
    // Its weight, for the lever of a grasp off its middle (suits_an_end_regrasp).
    if (const auto s = signals(); s && (s->measured & CHECKOUT_SIGNAL_WRIST))
      unread_weight_n_ = std::hypot(s->wrist_force_n[0], s->wrist_force_n[1], s->wrist_force_n[2]);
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
    return Trouble{"barcode_not_found",
                   decided.reason + " in " + std::to_string(scan.views_read()) + " views"};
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

int64_t CheckoutRunner::Run::record_item(const Found& f) {
  const std::optional<ledger::Product> product = j().ledger().product(f.read.gtin14);
  ledger::LineItemInput li = line_of(f, product);
  li.details = {{"view", f.view}, {"confirmations", f.read.confirmations}};
  if (!cfg().artifacts_root.empty()) {
    const std::string name = numbered("barcode", ++barcode_crops_);
    write_artifact(artifact_folder(cfg().artifacts_root, id_), name, f.crop_png);
    li.details["artifact"] = name;
  }
  const ledger::Event e = j().item(id_, li);
  ++result_.items;
  lost_.charged(li.gtin14);
  if (product && product->pack_mm) {
    const auto& mm = *product->pack_mm;
    charged_pack_m_ = std::array<double, 3>{mm[0] / 1e3, mm[1] / 1e3, mm[2] / 1e3};
  }
  return e.payload.at("line_no").get<int64_t>();
}

void CheckoutRunner::Run::void_item(const Found& f, int64_t line) {
  ledger::LineItemInput li = line_of(f, j().ledger().product(f.read.gtin14));
  li.voids_line = line;
  li.details = {{"why", "not in the bag"}};
  j().item(id_, li);
  --result_.items;
  lost_.lost_on_the_way(li.gtin14,
                        li.name ? *li.name + " (GTIN " + li.gtin14 + ")" : "GTIN " + li.gtin14);
}

ledger::LineItemInput CheckoutRunner::Run::line_of(const Found& f,
                                                   const std::optional<ledger::Product>& product) {
  ledger::LineItemInput li;
  li.gtin14 = f.read.gtin14;
  li.symbology = f.read.symbology;
  li.raw_text = f.read.text;
  if (product) {
    li.name = product->name;
    li.price_cents = product->price_cents;
  }
  return li;
}

}  // namespace checkout::runner
