#pragma once

/// @file
/// What the HTTP layer needs from the rest of checkoutd, and nothing more.
///
/// The HTTP server depends only on this interface; checkoutd's main adapts the
/// ledger and the lane manager to it. Every method is called from the server's
/// handler threads (never from an I/O thread), possibly from several threads at
/// once, so an implementation must be thread-safe. Methods may block (SQLite);
/// they must not throw except as documented: any other exception becomes a
/// `500` problem response and the server keeps serving.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace checkout::http {

/// Thrown by a backend method that this build or configuration does not provide
/// (e.g. no ledger wired yet). The server answers `503` with problem type
/// `unavailable` and the exception's message.
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown by a backend method for a request that is well-formed but wrong in its
/// content (an unknown lane, a bad filter value). The server answers `400` with
/// problem type `invalid-request` and the exception's message.
class BackendInvalidRequest : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One ledger event of one checkout. Events of a checkout have seq 1, 2, 3, ...
/// without gaps, in the order they were written to the ledger. An event is
/// announced to subscribers only after it is durable.
struct Event {
  std::string checkout_id;
  std::string lane;
  std::int64_t seq = 0;
  /// Dotted name, e.g. "checkout.state", "grasp.planned", "item.added".
  std::string type;
  /// Event specific. Convention the server and web page rely on: a string field
  /// `artifact` names an artifact of this checkout (see Artifact); the server then
  /// adds `artifact_url` when it sends the event.
  nlohmann::json payload = nlohmann::json::object();
  /// RFC 3339 UTC with milliseconds, e.g. "2026-12-14T02:03:04.567Z".
  std::string time;
  /// True on the last event a checkout will ever have (it reached completed,
  /// canceled or aborted). A checkout stream closes normally after sending it.
  bool terminal = false;
};

/// A line item: one item that left the table with a barcode read.
struct LineItem {
  std::int64_t line = 0;        ///< 1, 2, ... within the checkout
  std::string checkout_id;
  std::string lane;
  std::string gtin14;           ///< 14 digits, or empty for a non-retail symbol
  std::string symbology;        ///< e.g. "EAN-13"
  std::string raw_text;         ///< what the reader decoded
  std::string name;             ///< from the catalogue, empty if unknown
  std::optional<std::int64_t> price_cents;  ///< unset if the catalogue has no price
  std::string currency;         ///< ISO 4217, e.g. "EUR"
  std::string time;             ///< RFC 3339 UTC
  std::int64_t event_seq = 0;   ///< the event that recorded it
  bool voided = false;          ///< a later void row cancels it
};

/// A failure on the way: a missed grasp, a slip, an unread barcode, ...
struct Failure {
  std::string checkout_id;
  std::string lane;
  std::string kind;             ///< e.g. "grasp_missed", "slipped", "barcode_not_found"
  std::string message;
  bool needs_person = false;    ///< true when it put the checkout in needs_attention
  std::string time;
  std::int64_t event_seq = 0;
};

/// A stored picture belonging to a checkout.
struct ArtifactInfo {
  std::string name;             ///< URL-safe file name, e.g. "grasp-0003.png"
  std::string kind;             ///< "grasp_overlay" or "barcode_crop"
  std::string content_type;     ///< e.g. "image/png"
  std::int64_t event_seq = 0;
};

/// The bytes of an artifact.
struct Artifact {
  std::string content_type;
  std::string bytes;
};

/// The checkout resource as clients see it; derived from ledger rows.
struct Checkout {
  std::string id;
  std::string lane;
  /// accepted | executing | needs_attention | canceling | completed | canceled | aborted
  std::string state;
  std::string reason;           ///< why it is in needs_attention / aborted, else empty
  std::string created_at;
  std::string updated_at;
  std::int64_t last_seq = 0;    ///< seq of its newest event
  std::vector<LineItem> items;
  std::vector<Failure> failures;
  std::vector<ArtifactInfo> artifacts;
  std::int64_t total_cents = 0; ///< sum of priced, non-voided items
  std::string currency;
  /// The JSON body the checkout was started with (lane, options), as stored.
  nlohmann::json request = nlohmann::json::object();
  std::string started_by;       ///< name of the token that started it ("" if not recorded)
};

/// The POST /v1/checkouts request as the backend gets it.
struct StartRequest {
  std::string lane;             ///< from the body; required
  nlohmann::json body;          ///< the whole parsed body (canonical for comparisons)
  std::string idempotency_key;  ///< non-empty (the server refuses it missing)
  std::string principal;        ///< the token's name, for the ledger
};

/// What came of a start request.
struct StartResult {
  enum class Outcome {
    created,         ///< a new checkout, queued on its lane -> 202
    replayed,        ///< this key was used before with the same body -> 202, same checkout
    key_mismatch,    ///< this key was used before with another body -> 422
    key_in_flight,   ///< a request with this key is still being processed -> 409
    lane_busy,       ///< the lane runs another checkout -> 409
    unknown_lane,    ///< no such lane -> 404
  };
  Outcome outcome = Outcome::created;
  /// The checkout for created / replayed (the existing one for replayed);
  /// for lane_busy, optionally the checkout that occupies the lane.
  std::optional<Checkout> checkout;
  std::string message;          ///< human-readable detail for the error outcomes
};

/// What came of a cancel request.
struct CancelResult {
  enum class Outcome {
    accepted,        ///< cancel requested (or already requested) -> 202
    already_final,   ///< completed / canceled / aborted -> 409
    not_found,       ///< no such checkout -> 404
  };
  Outcome outcome = Outcome::accepted;
  std::optional<Checkout> checkout;
};

/// What came of a resume request (a person fixed what needed attention).
struct ResumeResult {
  enum class Outcome {
    accepted,        ///< the runner goes on -> 202
    not_waiting,     ///< the checkout is not in needs_attention -> 409
    not_found,       ///< no such checkout -> 404
  };
  Outcome outcome = Outcome::accepted;
  std::optional<Checkout> checkout;
};

/// A summary row of GET /v1/checkouts.
struct CheckoutSummary {
  std::string id;
  std::string lane;
  std::string state;
  std::string created_at;
  std::string updated_at;
  std::int64_t item_count = 0;
  std::int64_t total_cents = 0;
  std::string currency;
};

/// Filters of the list and ledger queries; unset fields do not filter.
struct QueryFilter {
  std::optional<std::string> lane;
  std::optional<std::string> state;       ///< list_checkouts only
  std::optional<std::string> checkout_id; ///< ledger_items / ledger_failures only
  std::optional<std::string> since;       ///< RFC 3339 or YYYY-MM-DD, inclusive
  std::optional<std::string> until;       ///< RFC 3339 or YYYY-MM-DD, exclusive
  std::optional<bool> needs_person;       ///< ledger_failures only
  std::size_t limit = 100;                ///< 1..1000, checked by the server
};

/// One bucket of GET /v1/ledger/totals.
struct TotalsRow {
  std::string period;           ///< "2026-12-14" for by=day
  std::string lane;
  std::int64_t checkouts = 0;
  std::int64_t items = 0;
  std::int64_t total_cents = 0;
  std::string currency;
};

/// A lane and what it does now.
struct Lane {
  std::string name;
  /// idle | busy | needs_attention | fault
  std::string state;
  std::optional<std::string> current_checkout;  ///< the active checkout, if any
  std::string message;
};

/// A plugin as the host sees it.
struct PluginInfo {
  std::string name;
  std::string kind;             ///< grasp_planner | barcode_reader | robot_driver
  std::string version;
  std::string file;
  bool loaded = false;
  std::string error;            ///< why it did not load, else empty
  /// "in_process" | "isolated" (its own worker process); empty when no lane uses it.
  std::string process;
};

/// GET /v1/health: 200 when ledger_ok and no problems, else 503.
struct Health {
  std::string version;          ///< checkoutd's version
  bool ledger_ok = false;       ///< the ledger can be read and its last integrity check passed
  std::string ledger_message;   ///< e.g. the SQLite error when not ok
  std::vector<std::string> plugins_loaded;  ///< names of the loaded plugins
  bool ledger_writable = true;  ///< false from a failed write until a write succeeds again
  std::size_t lanes = 0;             ///< lanes configured
  std::size_t lanes_in_service = 0;  ///< lanes not in fault
  /// Why the server cannot do its job, one line each (a full disk, every lane
  /// faulted, no plugin loaded, ...); each part of the backend adds its own.
  std::vector<std::string> problems;
  /// Why the store runs degraded though it sells (e.g. "replication lag: ..."); the
  /// status says "degraded" but the answer stays 200.
  std::vector<std::string> degraded;
};

/// What a live subscription follows.
struct StreamTopic {
  enum class Kind { checkout, lane };
  Kind kind = Kind::checkout;
  std::string id;               ///< checkout id or lane name
};

/// A live subscription; destroying it unsubscribes. After the destructor returns
/// the callback is never called again.
class Subscription {
 public:
  virtual ~Subscription() = default;
};

/// The backend of the HTTP API. Every method but health() has a default that
/// throws BackendUnavailable, so main can wire the parts as they come.
class ApiBackend {
 public:
  virtual ~ApiBackend() = default;

  /// Version, ledger state and loaded plugins. Must not block long: probes call it.
  virtual Health health() = 0;

  /// A number that moves whenever anything the checkout and ledger GETs show may
  /// have changed (the ledger's writes); GET bodies made at one value are reused
  /// while it stays. nullopt (the default): unknown, every GET reads afresh.
  /// Must be cheap and must not throw.
  virtual std::optional<std::uint64_t> data_version() { return std::nullopt; }

  /// Starts a checkout, applying the Idempotency-Key rules (see StartResult).
  /// @throws BackendInvalidRequest for a body the runner cannot accept.
  virtual StartResult start_checkout(const StartRequest& request);

  /// The checkout with that id, or nullopt.
  virtual std::optional<Checkout> get_checkout(const std::string& id);

  /// Requests a cancel, honoured by the runner at its next safe point.
  virtual CancelResult cancel_checkout(const std::string& id, const std::string& principal);

  /// Resumes a checkout waiting in needs_attention (operator role only).
  virtual ResumeResult resume_checkout(const std::string& id, const std::string& principal);

  /// Up to `limit` durable events of a checkout with seq > after_seq, in seq
  /// order; nullopt if there is no such checkout.
  virtual std::optional<std::vector<Event>> events(const std::string& id,
                                                   std::int64_t after_seq,
                                                   std::size_t limit);

  /// Checkouts matching the filter, newest first.
  virtual std::vector<CheckoutSummary> list_checkouts(const QueryFilter& filter);

  /// Line items matching the filter, newest first.
  virtual std::vector<LineItem> ledger_items(const QueryFilter& filter);

  /// Failures matching the filter, newest first.
  virtual std::vector<Failure> ledger_failures(const QueryFilter& filter);

  /// Totals per day (UTC) and lane within the filter, newest day first.
  virtual std::vector<TotalsRow> ledger_totals_by_day(const QueryFilter& filter);

  /// The lanes in configuration order.
  virtual std::vector<Lane> lanes();

  /// The plugins found, loaded or not.
  virtual std::vector<PluginInfo> plugins();

  /// The artifact `name` of checkout `id`, or nullopt.
  virtual std::optional<Artifact> artifact(const std::string& id, const std::string& name);

  /// Extra Prometheus text-format lines (checkouts by state, ledger size, ...),
  /// appended to the server's own metrics. Default: none.
  virtual std::string metrics_text();

  /// Calls `on_event` for every event of the topic announced from now on, in seq
  /// order per checkout, until the returned Subscription is destroyed. The
  /// callback must be cheap and must not block: the server only queues the event.
  /// It may be called from any thread, but not concurrently for one subscription.
  virtual std::unique_ptr<Subscription> subscribe(const StreamTopic& topic,
                                                  std::function<void(const Event&)> on_event);
};

}  // namespace checkout::http
