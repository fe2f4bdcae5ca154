// The checkout state machine of the paper (Klingbeil et al. 2011, Fig. 14) with
// every failure edge explicit and bounded. One runner drives one robot.
#ifndef CHECKOUT_SERVER_CHECKOUT_CHECKOUT_RUNNER_H_
#define CHECKOUT_SERVER_CHECKOUT_CHECKOUT_RUNNER_H_

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <string>

#include "checkout/grasp_signals.h"
#include "checkout/journal.h"
#include "checkout/lost_items.h"
#include "checkout/push_plan.h"
#include "checkout/table_check.h"
#include "plugin_host/plugin_host.h"

namespace checkout::runner {

/// Bounds and options of one runner. Every retry loop has a bound here.
struct RunnerConfig {
  int max_grasp_failures = 4;  ///< failed grasps (missed, slipped, two items, collision) per item
  int max_regrasps = 2;        ///< place-back-and-regrasp cycles when no barcode reads, per item
  /// Plans with no grasp on a table that is not empty, in a row. When the frame's
  /// camera pose is unknown the table plane cannot be placed: then this many plans
  /// with no grasp at all, in a row, count as "table clear" (and the event says so).
  int max_empty_plans = 2;
  int max_driver_faults = 2;   ///< driver faults or plugin errors per item
  int max_items = 60;          ///< items per checkout, a guard against a table that never clears
  int wrist_step_deg = 30;     ///< wrist roll between views, 0..360
  bool flip = true;            ///< after the wrist sweep, flip and sweep again
  /// Wrist roll between the flipped views. Flipped, the hidden face looks along the
  /// wrist axis at the camera, so a roll turns it only in the image, which the
  /// reader's in-plane tries (45 deg steps) already cover: robot_sim's 12 flipped
  /// views at 30 deg were one face 12 times (work seed 2, single x 30: 8 of the
  /// 24 views of an unread scan saved, no read lost; see the README).
  int flip_step_deg = 90;
  /// After the flipped sweep, a sweep with the item tilted halfway between upright
  /// and flipped (CHECKOUT_PRESENT_TILTED, drivers of ABI 1.3), at tilt_step_deg.
  /// Upright, a cylinder held across shows its flanks only where the pads cover
  /// them, and the flip shows only the fingertips' side: robot_sim work seed 1,
  /// single x 50, the flip replaced by the tilt read a tums bottle, a blister
  /// carton and a duct tape roll no view had read, and lost two cartons whose
  /// label the flip faces (README).
  bool tilt = true;
  int tilt_step_deg = 45;
  /// Views taken beside the one view that read a label no other view confirmed,
  /// at half a sweep step to either side, before the item is placed back unread:
  /// one reading is not charged (scan_evidence.h), and the views beside it see the
  /// same face a little turned (robot_sim work seeds 1-2, single x 50: 7 of 53
  /// unread scans had read once). 0: place back as before.
  int confirm_views = 2;
  uint32_t plan_top_n = 8;     ///< grasps asked of the planner per frame
  double tabu_radius_m = 0.02; ///< skip grasps this close to one that already failed on this item
  /// The runner cannot tell items apart, only where it grasps: a grasp farther
  /// than this (horizontally) from the last attempt is on another item, whose
  /// per-item bounds start afresh. In clutter the planner's next choice after a
  /// place-back is often another item (robot_sim very-cluttered: three unread
  /// items in a row used up one item's max_regrasps).
  double same_item_radius_m = 0.06;
  /// Grasp attempts since the last bagged item, on whichever items: the bound of
  /// a table where no item makes progress.
  int max_attempts_without_progress = 16;
  /// Items per checkout given up on and left on the table (set_aside.h) when their
  /// own bound is used up (max_regrasps: no view read the label; max_grasp_failures),
  /// so that the checkout goes on with the others and then asks a person to scan
  /// them. 0: the first such item stops the checkout for a person.
  int max_set_aside = 3;
  /// After no view read an item, its next grasp prefers a face pair not yet tried
  /// on it (grasp_faces.h): pairs whose widths differ by at most this are the same.
  /// The fingers' spread tells the width; robot_sim's boxes differ by >= 10 mm.
  double face_pair_tolerance_m = 0.008;
  /// When the planner finds no grasp on a table that is not empty, a driver that
  /// offers push (ABI 1.2) separates touching items first (push_plan.h).
  PushConfig push;
  /// true (checkoutd): needs_attention waits for a person (resume or cancel);
  /// false (experiments): the run ends in needs_attention.
  bool wait_on_needs_attention = true;
  /// "Table clear" from the depth frame (config runner.table_check).
  TableCheckConfig table_check;
  /// Held / missed / two items / slipped / collision from the gripper's signals
  /// (config runner.signals).
  GraspSignalConfig signals;
  std::string currency = "EUR";
  /// Where grasp overlays and barcode crops go (one folder per checkout); empty = none.
  std::filesystem::path artifacts_root;
  /// With artifacts_root: the colour views of a scan that read nothing, at this
  /// scale (0.25: 400 x 300 of robot_sim's 1600 x 1200, about 5 ms each), as
  /// view-<attempt>-<view>.png; 0 = none.
  double unread_view_scale = 0.25;
  /// When an item that left the hand counts as gone from the table (config runner.fell).
  FellConfig fell;
  /// Read view k on a thread of its own while the wrist turns to view k + 1
  /// (scan_loop.h): the same evidence in the same order, but when view k decides,
  /// the wrist has already turned once more; a slip in that turn is not charged.
  /// false: present, read, decide, one after the other.
  bool read_while_moving = true;
};

/// Requests to a running checkout from other threads, honoured at safe points
/// (nothing in the hand, or between two views).
class RunControl {
 public:
  enum class Wake { resumed, canceled, shutdown };
  void request_cancel();
  void request_shutdown();
  /// A person cleared what needed attention.
  void resume();
  bool cancel_requested() const;
  bool shutdown_requested() const;
  /// Blocks in needs_attention until resume, cancel or shutdown.
  Wake wait_for_person();

 private:
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool cancel_ = false, shutdown_ = false, resume_ = false;
};

/// How a run ended: completed, canceled, aborted, or needs_attention (only with
/// wait_on_needs_attention = false).
struct RunResult {
  std::string state;
  std::string reason;
  int items = 0;
  int grasp_attempts = 0;
  int regrasps = 0;
};

/// The plugin instances one runner drives; each used from one thread at a time (the
/// reader from the scan's read-ahead thread while a read is in flight).
/// In process (plugin_host.h) or isolated (isolated_plugins.h) alike.
struct RunnerPlugins {
  host::RobotDriverInterface& driver;
  host::GraspPlannerInterface& planner;
  host::BarcodeReaderInterface& reader;
};

class CheckoutRunner {
 public:
  CheckoutRunner(Journal& journal, RunnerPlugins plugins, RunnerConfig config);

  /// Runs checkout `checkout_id` (already created in the ledger, state accepted)
  /// until the table is clear, it is canceled, or it is aborted. Every step is a
  /// ledger event before anything else sees it.
  /// @throws ledger::LedgerError when the ledger cannot be written; the checkout
  ///   is then left unfinished and is closed as aborted on the next start.
  RunResult run(const std::string& checkout_id, RunControl& control);

 private:
  class Run;
  Journal& journal_;
  RunnerPlugins plugins_;
  RunnerConfig config_;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_CHECKOUT_RUNNER_H_
