// checkoutd --help: every flag and config file field, with its default.
#include "app/config.h"

namespace checkout::app {
namespace {

const char* const kHelp = R"(checkoutd: the autonomous checkout robot server.

Usage: checkoutd [--config FILE] [options]

With no options it listens on 127.0.0.1:8080, keeps its ledger in var/ledger.db
(relative to the working directory) and runs one lane, "lane-1", with the
robot_sim, grasp_klingbeil and barcode_retail plugins found next to the binary.
Flags override the config file, whatever their order.

Options:
  --config FILE          JSON config file (fields below). Unknown fields are errors.
  --listen HOST:PORT     address to serve HTTP and WebSocket on   [127.0.0.1:8080]
  --ledger PATH          SQLite ledger file, created if missing   [var/ledger.db]
  --catalogue FILE       product catalogue (JSON) to load into the ledger at start
  --currency CODE        ISO 4217 currency of prices              [EUR]
  --plugin-dir DIR       folder to search for plugins; repeatable, searched first
  --robot-driver NAME    robot-driver plugin for every lane       [robot_sim]
  --grasp-planner NAME   grasp-planner plugin for every lane      [grasp_klingbeil]
  --barcode-reader NAME  barcode-reader plugin for every lane     [barcode_retail]
  --lanes N              run N lanes named lane-1 .. lane-N       [1]
  --token NAME:ROLE:SECRET
                         a bearer token; ROLE is pos, operator or read-only;
                         SECRET at least 16 characters; repeatable. Without any
                         token, every route that needs one answers 401.
  --web-root DIR         folder of the operator page served at /
  --artifacts DIR        where grasp overlays and barcode crops go [var/artifacts]
  --log-level LEVEL      debug, info, warning or error             [info]
  --check-config         validate the configuration, print it as JSON, exit
  --help                 this text
  --version              print the version

Config file fields (all optional):
  listen, ledger, catalogue, currency, web_root, artifacts_dir, log_level,
  io_threads [1], handler_threads [one per core, at least 2]
  plugin_dirs: ["DIR", ...]
  plugins: {"robot_driver": NAME | {"name": NAME, "config": {...},
                                     "process": "isolated" | "in_process",
                                     "timeout_ms": MS | {"execute_grasp": MS, ...}},
            "grasp_planner": ..., "barcode_reader": ...}    defaults for every lane
           process ["isolated" for robot_driver and grasp_planner, "in_process"
           for barcode_reader]: isolated runs the plugin in a
           checkout-plugin-worker process; a crash, a call past its timeout_ms
           (default 30000, create 60000) or a malformed answer kills the worker,
           is a driver fault / plugin error for the checkout, and the next call
           starts a new worker.
  lanes: N | [{"name": "lane-1", "robot_driver": ..., ...}, ...]
  tokens: [{"name": "pos-1", "role": "pos", "secret": "..."}]
  limits: {body_bytes, header_bytes, websocket_message_bytes, websocket_queue_events,
           max_connections, max_connections_per_client, pipeline_depth, json_depth,
           idle_timeout_ms, write_timeout_ms, websocket_idle_timeout_ms,
           shutdown_grace_ms, cancel_grace_ms}
           cancel_grace_ms [10000]: a cancel or SIGTERM waits this long for a
           checkout's safe point; then the plugin call it is in is abandoned as
           hung (checkout aborted, needs a person; lane out of service).
  runner: {max_grasp_failures, max_regrasps, max_empty_plans, max_driver_faults,
           max_items, wrist_step_deg, flip, flip_step_deg,
           tilt [true], tilt_step_deg [45]: a sweep tilted halfway between upright and
           flipped (drivers of ABI 1.3),
           confirm_views [2]: views beside the one view that read a label no other
           view confirmed, before the item is placed back unread,
           plan_top_n, tabu_radius_m,
           same_item_radius_m, max_attempts_without_progress,
           max_set_aside [3]: items given up on (no barcode read after max_regrasps,
           max_grasp_failures) left on the table while the checkout goes on,
           signals: {closed_opening_m, min_pad_force_n, two_items_extra_m,
                     slip_opening_drop_m, slip_effort_fraction, collision_wrist_force_n,
                     hold_safety [0], hold_friction [0.3], hold_min_n [20]: a lifted item
                     is held with hold_safety x its weight / (2 hold_friction) per
                     finger, at least hold_min_n (drivers with set_grip_force),
                     squeeze_pad_fraction [0.95]: pads pressing on average less than
                     this fraction of the effort after the lift or a view mean the
                     item is squeezed out of the hand: it is set down and grasped
                     again; 0 = never},
           table_check: {min_height_m, max_height_m, min_blob_px,
                         workspace_x: [lo, hi], workspace_y: [lo, hi]},
           face_pair_tolerance_m [0.008], unread_view_scale [0.25],
           read_while_moving [true]: read a view while the wrist turns to the next,
           push: {max_pushes [2], clearance_m [0.03], overtravel_m [0.03],
                 into_view_reach_m [0.25]},
           fell: {gone_share [0.6], slip_gone_m2 [0.003], placed_back_gone_share [0.9],
                 gone_volume_m3 [1e-4], bag_excess_m2 [0.0012], bag_far_gone_m2 [0.0012],
                 bag_far_lost_m3 [1e-4], bag_reach_margin_m [0.02], cell_m [0.01]}: an item
                 that slipped from the hand (placed back unread) left the table when the
                 next frame shows gone_share (placed_back_gone_share) of its footprint,
                 or for a slip slip_gone_m2, less of the table covered, or, when nothing
                 was bagged, gone_volume_m3 less raised above it; after a bag,
                 bag_excess_m2 less covered than the bagged item's largest face
                 (catalogue pack_mm) could cover, or bag_far_gone_m2 less covered
                 (bag_far_lost_m3 less raised) farther from the grasp than the bagged
                 pack reaches (+ bag_reach_margin_m) than newly covered (raised)}
  replication: {store_id, connection_file | connection_env [CHECKOUT_CENTRAL_DB],
                batch_size [500], poll_ms [200], retry_min_ms [500], retry_max_ms [30000],
                lag_alert_events [10000], lag_alert_seconds [300]}
                ships the ledger to the chain's PostgreSQL; the connection string is
                read from the file or the variable at start and never logged

Token secrets that are placeholders ("REPLACE-with-...", "changeme", ...) are
refused. checkoutd speaks plain HTTP: off loopback, put a TLS proxy in front of
it (nginx, Caddy, stunnel) listening on the LAN and forwarding to 127.0.0.1.

Signals: SIGINT or SIGTERM stop accepting requests, let running checkouts reach
a safe point (they end "aborted") within cancel_grace_ms, finish the ledger
write in progress and exit 0.
Exit codes: 0 clean stop, 1 cannot listen, 2 bad configuration, 3 the ledger
cannot be opened for writing (a restart does not help: fix the file first).
)";

}  // namespace

std::string help_text() { return kHelp; }

}  // namespace checkout::app
