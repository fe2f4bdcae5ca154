// One checkout run's state (CheckoutRunner::Run), shared by the runner's two
// halves: checkout_runner.cc (the item loop, its edges and bounds) and
// checkout_run_scan.cc (grasp, lift, scan, bag). Internal to the runner.
#ifndef CHECKOUT_SERVER_CHECKOUT_CHECKOUT_RUN_H_
#define CHECKOUT_SERVER_CHECKOUT_CHECKOUT_RUN_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "checkout/checkout_runner.h"
#include "checkout/grasp_faces.h"
#include "checkout/scan_loop.h"
#include "checkout/set_aside.h"

namespace checkout::runner {

// Ways an item's handling ends other than "bagged"; each maps to a failure kind.
struct Trouble {
  std::string kind;
  std::string message;
};

// The SDK's grasp result as a failure kind ("missed", "slipped", ...).
const char* result_name(int32_t r);
// "<stem>-<n, 4 digits>.png": the artifact names of one checkout.
std::string numbered(const char* stem, int n);

// State of one run: counters, the item in hand, and the steps as methods.
class CheckoutRunner::Run {
 public:
  Run(CheckoutRunner& r, const std::string& id, RunControl& control)
      : r_(r), id_(id), control_(control) {}

  RunResult go();

 private:
  Journal& j() { return r_.journal_; }
  const RunnerConfig& cfg() const { return r_.config_; }
  host::RobotDriverInterface& driver() { return r_.plugins_.driver; }

  // Records the trouble, and when its bound is used up asks for a person.
  std::optional<RunResult> handle(const Trouble& t);

  // Leaves the item whose own bound `why` used up on the table, where it was last
  // grasped, and goes on with the others; false when max_set_aside are already.
  bool set_aside(const Trouble& t, const std::string& why);

  std::optional<RunResult> needs_person(const std::string& kind, const std::string& reason);

  // Nothing in the hand: cancel and shutdown are honoured here.
  std::optional<RunResult> at_safe_point(bool holding);

  RunResult finish(const std::string& state, const std::string& reason);

  void reset_item_counters();

  // Per-item bounds follow the item, as far as its place tells: a grasp away from
  // the last attempt's spot is on another item.
  void note_spot(const checkout_grasp& g);

  // A grasp near the last attempt's spot, i.e. on the same item as far as its place tells.
  bool near_last(const checkout_grasp& g) const;

  // A grasp on the item whose label no view read, across a face pair already tried.
  bool tried_before(const FacePair& f) const;

  // Nothing graspable on a table that is not empty: push the largest outline's end
  // aside (or `target`'s, one of `blobs`), within the bound, when the driver can.
  // Returns true when it pushed.
  bool push_apart(const std::vector<TableBlob>& blobs, const TableBlob* target = nullptr);

  bool is_tabu(const checkout_grasp& g) const;

  // "Table clear" from the frame alone. With a known camera pose: nothing rises
  // above the table. An item the last frame showed that was not bagged since and
  // is gone now fell somewhere (off the table, to the floor): a person must look.
  // With an unknown pose: the planner found nothing max_empty_plans times in a row.
  std::optional<Trouble> table_clear_now(const TableCheck& tc, bool& table_clear);

  // One pass: capture, plan, grasp, lift, scan, bag. Returns the trouble, if any.
  std::optional<Trouble> one_item(bool& table_clear);

  std::optional<Trouble> grasp_lift_scan(const checkout_grasp& g);

  void recount(const TableCheck& tc, const std::vector<TableBlob>& blobs);

  // A verdict on the grasp: from the gripper's signals when the driver reports
  // them (ABI 1.1), else the driver's own verdict (an ABI 1.0 driver). The event
  // carries only what the verdict came from, never the driver's prose, which a
  // simulator may write from its true state.
  struct Judged {
    int32_t result = CHECKOUT_GRASP_HELD;
    std::string message;
    nlohmann::json event;
    bool in_hand = false;  // a pad is still pressed after a failed hold
    std::optional<checkout_gripper_signals> signals;  // what the verdict was read from
  };

  Judged from_driver(const checkout_grasp_outcome& o);

  std::optional<checkout_gripper_signals> signals();

  Judged judge_close(const checkout_grasp_outcome& o, const checkout_grasp& g);

  Judged judge_hold(const checkout_grasp_outcome& o);

  // After a lift that held: hold the item with a force from its weight (drivers
  // with set_grip_force; hold_safety on, or this item was squeezed out of a
  // grasp before), which becomes the effort the slip rule expects.
  void hold_by_weight();

  // After the lift or a view: an item the pads press less than the fingers push
  // (signals `s`) is being squeezed out of the hand (squeezed_out). It is set down
  // where it was picked up and the grasp `g` becomes tabu; `after` names the step.
  // nullopt when it is held as it should be.
  std::optional<Trouble> set_down_if_squeezed(const checkout_grasp& g, const std::string& after,
                                              const std::optional<checkout_gripper_signals>& s);

  // Something may still be in the hand after a failed hold: set it down where it
  // was picked up rather than carry it along.
  void put_down(const std::string& why);

  std::optional<Trouble> grasp_failed(const checkout_grasp& g, const Judged& o);

  // Wrist sweep, then the flip and another sweep, until the evidence across
  // views decides (scan_evidence.h): charge, needs_attention, or not found. With
  // read_while_moving, view k is read on another thread while the wrist turns to
  // view k + 1; its evidence still comes first, and a slip in that turn means the
  // item is no longer there to charge.
  std::optional<Trouble> scan_and_bag(const checkout_grasp& g);

  // @returns the line number the ledger gave the item.
  int64_t record_item(const Found& f);

  void void_item(const Found& f, int64_t line);

  /// The ledger line of a reading; `product` is its catalogue entry, if any.
  ledger::LineItemInput line_of(const Found& f, const std::optional<ledger::Product>& product);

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
  std::optional<std::array<double, 3>> charged_pack_m_;  // the last charged item's, per catalogue
  SetAside set_aside_;          // items given up on, left on the table for a person
  std::string last_trouble_ = "none";
  int nothing_planned_ = 0;            // frames in a row with no grasp at all (pose unknown)
  std::vector<FacePair> tried_faces_;  // face pairs of this item grasped with no read
  double unread_weight_n_ = 0;         // the wrist force holding it at its last unread scan
  FacePair current_face_;              // of the grasp in hand
  int pushes_ = 0;                     // pushes since the last bagged item
  bool squeezed_before_ = false;       // this item slid out of a grasp: held gently since
  std::optional<checkout_gripper_signals> closed_;  // signals when the grasp closed
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_CHECKOUT_RUN_H_
