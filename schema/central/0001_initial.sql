-- The chain's central copy of every store's ledger (PostgreSQL 15). Each store's
-- checkoutd ships its SQLite ledger's events in gseq order; every row is keyed by
-- (store_id, gseq) of the event that made it, so a batch sent twice cannot land
-- twice. Append-only as in the store: rows are never updated or deleted (triggers
-- hold even for the owner; grants keep the store and reader roles to INSERT and
-- SELECT). The one row that moves is a store's cursor, and only forwards.

CREATE TABLE store_cursors (
  store_id      text PRIMARY KEY CHECK (store_id ~ '^[a-z0-9][a-z0-9_-]{0,63}$'),
  last_gseq     bigint NOT NULL DEFAULT 0 CHECK (last_gseq >= 0),
  last_event_at timestamptz,          -- the store's time of the event at last_gseq
  batches       bigint NOT NULL DEFAULT 0,
  updated_at    timestamptz NOT NULL DEFAULT now()
);

CREATE TABLE events (
  store_id    text NOT NULL REFERENCES store_cursors (store_id),
  gseq        bigint NOT NULL CHECK (gseq >= 1),
  checkout_id text NOT NULL,
  lane        text NOT NULL,
  seq         bigint NOT NULL CHECK (seq >= 1),
  at          timestamptz NOT NULL,
  type        text NOT NULL,
  payload     jsonb NOT NULL,
  shipped_at  timestamptz NOT NULL DEFAULT now(),
  PRIMARY KEY (store_id, gseq),
  UNIQUE (store_id, checkout_id, seq)
);

-- gseq: the checkout's first event, shipped in the same batch as (or before) it.
CREATE TABLE checkouts (
  store_id   text NOT NULL,
  gseq       bigint NOT NULL,
  id         text NOT NULL,
  lane       text NOT NULL,
  created_at timestamptz NOT NULL,
  currency   char(3) NOT NULL,
  request    jsonb NOT NULL,
  PRIMARY KEY (store_id, gseq),
  UNIQUE (store_id, id),
  FOREIGN KEY (store_id, gseq) REFERENCES events (store_id, gseq)
);

CREATE TABLE line_items (
  store_id    text NOT NULL,
  gseq        bigint NOT NULL,
  checkout_id text NOT NULL,
  line_no     bigint NOT NULL CHECK (line_no >= 1),
  gtin14      char(14) NOT NULL CHECK (gtin14 ~ '^[0-9]{14}$'),
  symbology   text NOT NULL,
  raw_text    text NOT NULL,
  name        text,
  price_cents bigint CHECK (price_cents IS NULL OR price_cents >= 0),
  voids_line  bigint,
  at          timestamptz NOT NULL,
  PRIMARY KEY (store_id, gseq),
  UNIQUE (store_id, checkout_id, line_no),
  FOREIGN KEY (store_id, gseq) REFERENCES events (store_id, gseq),
  FOREIGN KEY (store_id, checkout_id) REFERENCES checkouts (store_id, id)
);

CREATE TABLE failures (
  store_id        text NOT NULL,
  gseq            bigint NOT NULL,
  checkout_id     text NOT NULL,
  kind            text NOT NULL,
  message         text NOT NULL,
  needs_attention boolean NOT NULL,
  at              timestamptz NOT NULL,
  PRIMARY KEY (store_id, gseq),
  FOREIGN KEY (store_id, gseq) REFERENCES events (store_id, gseq),
  FOREIGN KEY (store_id, checkout_id) REFERENCES checkouts (store_id, id)
);

CREATE INDEX events_by_type ON events (type, store_id);
CREATE INDEX line_items_by_time ON line_items (at);
CREATE INDEX line_items_by_gtin ON line_items (gtin14);
CREATE INDEX failures_by_lane ON failures (store_id, checkout_id);

CREATE FUNCTION refuse_change() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  RAISE EXCEPTION 'central ledger is append-only: % cannot be %', TG_TABLE_NAME,
    CASE TG_OP WHEN 'UPDATE' THEN 'updated' WHEN 'DELETE' THEN 'deleted' ELSE 'truncated' END
    USING ERRCODE = 'integrity_constraint_violation';
END $$;

CREATE FUNCTION cursor_moves_forward() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  IF NEW.store_id <> OLD.store_id OR NEW.last_gseq < OLD.last_gseq THEN
    RAISE EXCEPTION 'store cursor % can only move forward (% -> %)', OLD.store_id, OLD.last_gseq,
      NEW.last_gseq USING ERRCODE = 'integrity_constraint_violation';
  END IF;
  RETURN NEW;
END $$;

CREATE TRIGGER events_append_only BEFORE UPDATE OR DELETE ON events
  FOR EACH ROW EXECUTE FUNCTION refuse_change();
CREATE TRIGGER events_no_truncate BEFORE TRUNCATE ON events
  FOR EACH STATEMENT EXECUTE FUNCTION refuse_change();
CREATE TRIGGER checkouts_append_only BEFORE UPDATE OR DELETE ON checkouts
  FOR EACH ROW EXECUTE FUNCTION refuse_change();
CREATE TRIGGER checkouts_no_truncate BEFORE TRUNCATE ON checkouts
  FOR EACH STATEMENT EXECUTE FUNCTION refuse_change();
CREATE TRIGGER line_items_append_only BEFORE UPDATE OR DELETE ON line_items
  FOR EACH ROW EXECUTE FUNCTION refuse_change();
CREATE TRIGGER line_items_no_truncate BEFORE TRUNCATE ON line_items
  FOR EACH STATEMENT EXECUTE FUNCTION refuse_change();
CREATE TRIGGER failures_append_only BEFORE UPDATE OR DELETE ON failures
  FOR EACH ROW EXECUTE FUNCTION refuse_change();
CREATE TRIGGER failures_no_truncate BEFORE TRUNCATE ON failures
  FOR EACH STATEMENT EXECUTE FUNCTION refuse_change();
CREATE TRIGGER store_cursors_forward BEFORE UPDATE ON store_cursors
  FOR EACH ROW EXECUTE FUNCTION cursor_moves_forward();
CREATE TRIGGER store_cursors_no_delete BEFORE DELETE ON store_cursors
  FOR EACH ROW EXECUTE FUNCTION refuse_change();
CREATE TRIGGER store_cursors_no_truncate BEFORE TRUNCATE ON store_cursors
  FOR EACH STATEMENT EXECUTE FUNCTION refuse_change();

-- Roles: checkout_store for the stores' shippers, checkout_reader for head office.
-- Created here when the migrating role may; an administrator grants them to login
-- roles (GRANT checkout_store TO store_0042).
DO $$
BEGIN
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'checkout_store') THEN
    CREATE ROLE checkout_store NOLOGIN;
  END IF;
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'checkout_reader') THEN
    CREATE ROLE checkout_reader NOLOGIN;
  END IF;
END $$;

REVOKE ALL ON store_cursors, events, checkouts, line_items, failures FROM PUBLIC;
GRANT SELECT, INSERT ON events, checkouts, line_items, failures TO checkout_store;
GRANT SELECT, INSERT ON store_cursors TO checkout_store;
GRANT UPDATE (last_gseq, last_event_at, batches, updated_at) ON store_cursors TO checkout_store;
GRANT SELECT ON store_cursors, events, checkouts, line_items, failures TO checkout_reader;
