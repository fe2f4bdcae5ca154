-- The sales ledger. Append-only: rows of checkouts, events, line_items, failures
-- and idempotency_keys are never updated or deleted; a correction is a new row
-- (a void line item, a state event). State shown to clients derives from the rows.
-- Money in integer minor units (cents) with a currency code; GTINs as 14 digits.

CREATE TABLE checkouts (
  id           TEXT PRIMARY KEY,
  lane         TEXT NOT NULL,
  created_at   TEXT NOT NULL,
  currency     TEXT NOT NULL CHECK (length(currency) = 3),
  request_json TEXT NOT NULL CHECK (json_valid(request_json))
) STRICT;

-- One row per step of a checkout; seq counts 1, 2, ... per checkout. The rowid is
-- a ledger-wide order used by lane-wide streams.
CREATE TABLE events (
  gseq        INTEGER PRIMARY KEY,
  checkout_id TEXT NOT NULL REFERENCES checkouts (id),
  seq         INTEGER NOT NULL CHECK (seq >= 1),
  at          TEXT NOT NULL,
  type        TEXT NOT NULL,
  payload     TEXT NOT NULL CHECK (json_valid(payload)),
  UNIQUE (checkout_id, seq)
) STRICT;

CREATE TABLE line_items (
  id          INTEGER PRIMARY KEY,
  checkout_id TEXT NOT NULL REFERENCES checkouts (id),
  line_no     INTEGER NOT NULL CHECK (line_no >= 1),
  event_seq   INTEGER NOT NULL,
  gtin14      TEXT NOT NULL CHECK (length(gtin14) = 14 AND gtin14 NOT GLOB '*[^0-9]*'),
  symbology   TEXT NOT NULL,
  raw_text    TEXT NOT NULL,
  name        TEXT,
  price_cents INTEGER CHECK (price_cents IS NULL OR price_cents >= 0),
  voids_line  INTEGER,
  at          TEXT NOT NULL,
  UNIQUE (checkout_id, line_no),
  FOREIGN KEY (checkout_id, event_seq) REFERENCES events (checkout_id, seq)
) STRICT;

CREATE TABLE failures (
  id              INTEGER PRIMARY KEY,
  checkout_id     TEXT NOT NULL REFERENCES checkouts (id),
  event_seq       INTEGER NOT NULL,
  kind            TEXT NOT NULL,
  message         TEXT NOT NULL,
  needs_attention INTEGER NOT NULL CHECK (needs_attention IN (0, 1)),
  at              TEXT NOT NULL,
  FOREIGN KEY (checkout_id, event_seq) REFERENCES events (checkout_id, seq)
) STRICT;

CREATE TABLE idempotency_keys (
  key          TEXT PRIMARY KEY,
  request_hash TEXT NOT NULL,
  checkout_id  TEXT NOT NULL REFERENCES checkouts (id),
  created_at   TEXT NOT NULL
) STRICT;

-- The product catalogue is reference data, not sales: prices may be updated.
CREATE TABLE products (
  gtin14      TEXT PRIMARY KEY CHECK (length(gtin14) = 14 AND gtin14 NOT GLOB '*[^0-9]*'),
  name        TEXT NOT NULL,
  price_cents INTEGER NOT NULL CHECK (price_cents >= 0),
  currency    TEXT NOT NULL CHECK (length(currency) = 3)
) STRICT;

CREATE INDEX events_by_type ON events (type, checkout_id);
CREATE INDEX checkouts_by_lane ON checkouts (lane, created_at);
CREATE INDEX line_items_by_time ON line_items (at);
CREATE INDEX failures_by_time ON failures (at);

-- The state of a checkout is the payload of its latest 'state' event.
CREATE VIEW checkout_states AS
  SELECT e.checkout_id, json_extract(e.payload, '$.state') AS state,
         coalesce(json_extract(e.payload, '$.reason'), '') AS reason, e.at AS state_at
  FROM events e
  WHERE e.type = 'checkout.state'
    AND e.seq = (SELECT max(seq) FROM events x WHERE x.checkout_id = e.checkout_id AND x.type = 'checkout.state');

-- Append-only. With recursive_triggers=ON (set on every connection) the delete
-- half of INSERT OR REPLACE fires the DELETE triggers too, so REPLACE is refused.
CREATE TRIGGER checkouts_no_update BEFORE UPDATE ON checkouts
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: checkouts cannot be updated'); END;
CREATE TRIGGER checkouts_no_delete BEFORE DELETE ON checkouts
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: checkouts cannot be deleted'); END;
CREATE TRIGGER events_no_update BEFORE UPDATE ON events
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: events cannot be updated'); END;
CREATE TRIGGER events_no_delete BEFORE DELETE ON events
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: events cannot be deleted'); END;
CREATE TRIGGER line_items_no_update BEFORE UPDATE ON line_items
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: line_items cannot be updated'); END;
CREATE TRIGGER line_items_no_delete BEFORE DELETE ON line_items
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: line_items cannot be deleted'); END;
CREATE TRIGGER failures_no_update BEFORE UPDATE ON failures
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: failures cannot be updated'); END;
CREATE TRIGGER failures_no_delete BEFORE DELETE ON failures
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: failures cannot be deleted'); END;
CREATE TRIGGER idempotency_keys_no_update BEFORE UPDATE ON idempotency_keys
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: idempotency_keys cannot be updated'); END;
CREATE TRIGGER idempotency_keys_no_delete BEFORE DELETE ON idempotency_keys
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: idempotency_keys cannot be deleted'); END;
