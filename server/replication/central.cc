#include "replication/central.h"

#include <cassert>

namespace checkout::replication {
namespace {

// Any constant both the shippers and the tool use; "ckout" in ASCII.
constexpr const char* kMigrationLock = "SELECT pg_advisory_lock(435761394036)";
constexpr const char* kMigrationUnlock = "SELECT pg_advisory_unlock(435761394036)";

constexpr const char* kInsertEvents = R"sql(
  INSERT INTO events (store_id, gseq, checkout_id, lane, seq, at, type, payload)
  SELECT $1, gseq, checkout_id, lane, seq, at::timestamptz, type, payload
  FROM json_to_recordset($2::json) AS x(gseq bigint, checkout_id text, lane text, seq bigint,
                                        at text, type text, payload jsonb))sql";

constexpr const char* kInsertCheckouts = R"sql(
  INSERT INTO checkouts (store_id, gseq, id, lane, created_at, currency, request)
  SELECT $1, gseq, id, lane, created_at::timestamptz, currency, request
  FROM json_to_recordset($2::json) AS x(gseq bigint, id text, lane text, created_at text,
                                        currency text, request jsonb))sql";

constexpr const char* kInsertLineItems = R"sql(
  INSERT INTO line_items (store_id, gseq, checkout_id, line_no, gtin14, symbology, raw_text, name,
                          price_cents, voids_line, at)
  SELECT $1, gseq, checkout_id, line_no, gtin14, symbology, raw_text, name, price_cents, voids_line,
         at::timestamptz
  FROM json_to_recordset($2::json) AS x(gseq bigint, checkout_id text, line_no bigint, gtin14 text,
                                        symbology text, raw_text text, name text, price_cents bigint,
                                        voids_line bigint, at text))sql";

constexpr const char* kInsertFailures = R"sql(
  INSERT INTO failures (store_id, gseq, checkout_id, kind, message, needs_attention, at)
  SELECT $1, gseq, checkout_id, kind, message, needs_attention, at::timestamptz
  FROM json_to_recordset($2::json) AS x(gseq bigint, checkout_id text, kind text, message text,
                                        needs_attention boolean, at text))sql";

constexpr const char* kCursorSelect =
    "SELECT store_id, last_gseq, coalesce(to_char(last_event_at AT TIME ZONE 'UTC', "
    "'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'), ''), batches, "
    "to_char(updated_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'), "
    "extract(epoch FROM now() - updated_at)::float8 FROM store_cursors ";

StoreCursor cursor_from(const PgResult& r, int row) {
  return StoreCursor{r.text(row, 0),  r.int64(row, 1), r.text(row, 2),
                     r.int64(row, 3), r.text(row, 4),  std::stod(r.text(row, 5))};
}

}  // namespace

int central_version(PgConnection& db) {
  auto t = db.exec("SELECT to_regclass('central_schema_migrations') IS NOT NULL");
  if (t.text(0, 0) != "t") return 0;
  return static_cast<int>(
      db.exec("SELECT coalesce(max(version), 0) FROM central_schema_migrations").int64(0, 0));
}

int migrate_central(PgConnection& db) {
  const auto& all = central_migrations();
  const int newest = all.empty() ? 0 : all.back().version;
  // Most starts find the schema current: no lock, no DDL privileges needed.
  int v = central_version(db);
  if (v == newest) return v;
  db.exec(kMigrationLock);
  struct Unlock {
    PgConnection& db;
    ~Unlock() {
      try {
        if (db.ok()) db.exec(kMigrationUnlock);
      } catch (const PgError&) {
        // Session locks end with the session.
      }
    }
  } unlock{db};
  if (central_version(db) == 0) {
    db.exec_script(
        "CREATE TABLE IF NOT EXISTS central_schema_migrations (version integer PRIMARY KEY, "
        "name text NOT NULL, applied_at timestamptz NOT NULL DEFAULT now())");
  }
  v = central_version(db);
  if (v > newest)
    throw std::runtime_error("the central database is at schema version " + std::to_string(v) +
                             ", newer than this binary's " + std::to_string(newest));
  for (const auto& m : all) {
    if (m.version <= v) continue;
    PgTransaction tx(db);
    try {
      db.exec_script(m.sql);
    } catch (const PgError& e) {
      throw PgError("central migration " + m.name + ": " + e.what(), e.sqlstate());
    }
    db.exec("INSERT INTO central_schema_migrations (version, name) VALUES ($1, $2)",
            {std::to_string(m.version), m.name});
    tx.commit();
    v = m.version;
  }
  return v;
}

int64_t open_store(PgConnection& db, const std::string& store_id) {
  db.exec("INSERT INTO store_cursors (store_id) VALUES ($1) ON CONFLICT (store_id) DO NOTHING",
          {store_id});
  return db.exec("SELECT last_gseq FROM store_cursors WHERE store_id = $1", {store_id}).int64(0, 0);
}

std::optional<StoreCursor> store_cursor(PgConnection& db, const std::string& store_id) {
  auto r = db.exec(std::string(kCursorSelect) + "WHERE store_id = $1", {store_id});
  if (r.rows() == 0) return std::nullopt;
  return cursor_from(r, 0);
}

std::vector<StoreCursor> store_cursors(PgConnection& db) {
  auto r = db.exec(std::string(kCursorSelect) + "ORDER BY store_id");
  std::vector<StoreCursor> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(cursor_from(r, i));
  return out;
}

void write_batch(PgConnection& db, const std::string& store_id, const Batch& b) {
  assert(b.hi > b.lo);
  PgTransaction tx(db);
  // The cursor first: its row lock serialises two shippers of one store id, and the
  // loser learns it before writing anything.
  auto moved = db.exec(
      "UPDATE store_cursors SET last_gseq = $2, last_event_at = $3::timestamptz, batches = batches "
      "+ 1, "
      "updated_at = now() WHERE store_id = $1 AND last_gseq = $4",
      {store_id, std::to_string(b.hi), b.last_event_at, std::to_string(b.lo)});
  if (moved.affected() != 1)
    throw CursorMoved("store '" + store_id + "': the central cursor is no longer at gseq " +
                      std::to_string(b.lo) + " (is a second checkoutd shipping as this store?)");
  db.exec(kInsertEvents, {store_id, b.events_json});
  db.exec(kInsertCheckouts, {store_id, b.checkouts_json});
  db.exec(kInsertLineItems, {store_id, b.line_items_json});
  db.exec(kInsertFailures, {store_id, b.failures_json});
  tx.commit();
}

}  // namespace checkout::replication
