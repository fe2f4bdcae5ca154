-- Hardening after the attack run of issue 13.
--
-- 1. Idempotency keys belong to the token that used them: another POS reusing a
--    key gets its own checkout, not the first POS's replayed. Keys stored before
--    this migration were global; they keep principal '' and still match any token.
-- 2. Who started a checkout (the token's name).
-- 3. Append-only without relying on recursive_triggers (a per-connection setting
--    the sqlite3 shell does not set): BEFORE INSERT triggers refuse a row whose key
--    exists, so INSERT OR REPLACE and upserts fail on every connection.
-- 4. A finished checkout (completed, canceled, aborted) takes no more events: a
--    plugin call abandoned as hung that returns later cannot write over the end.

CREATE TABLE idempotency_keys_v2 (
  principal    TEXT NOT NULL,
  key          TEXT NOT NULL,
  request_hash TEXT NOT NULL,
  checkout_id  TEXT NOT NULL REFERENCES checkouts (id),
  created_at   TEXT NOT NULL,
  PRIMARY KEY (principal, key)
) STRICT;
INSERT INTO idempotency_keys_v2 (principal, key, request_hash, checkout_id, created_at)
  SELECT '', key, request_hash, checkout_id, created_at FROM idempotency_keys;
-- DROP TABLE deletes without firing the DELETE trigger; the table's triggers go with it.
DROP TABLE idempotency_keys;
ALTER TABLE idempotency_keys_v2 RENAME TO idempotency_keys;
CREATE TRIGGER idempotency_keys_no_update BEFORE UPDATE ON idempotency_keys
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: idempotency_keys cannot be updated'); END;
CREATE TRIGGER idempotency_keys_no_delete BEFORE DELETE ON idempotency_keys
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: idempotency_keys cannot be deleted'); END;

ALTER TABLE checkouts ADD COLUMN started_by TEXT NOT NULL DEFAULT '';

CREATE TRIGGER checkouts_no_replace BEFORE INSERT ON checkouts
  WHEN EXISTS (SELECT 1 FROM checkouts WHERE id = NEW.id)
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: that checkout exists'); END;
CREATE TRIGGER events_no_replace BEFORE INSERT ON events
  WHEN EXISTS (SELECT 1 FROM events WHERE gseq = NEW.gseq)
    OR EXISTS (SELECT 1 FROM events WHERE checkout_id = NEW.checkout_id AND seq = NEW.seq)
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: that event exists'); END;
CREATE TRIGGER line_items_no_replace BEFORE INSERT ON line_items
  WHEN EXISTS (SELECT 1 FROM line_items WHERE id = NEW.id)
    OR EXISTS (SELECT 1 FROM line_items WHERE checkout_id = NEW.checkout_id AND line_no = NEW.line_no)
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: that line item exists'); END;
CREATE TRIGGER failures_no_replace BEFORE INSERT ON failures
  WHEN EXISTS (SELECT 1 FROM failures WHERE id = NEW.id)
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: that failure exists'); END;
CREATE TRIGGER idempotency_keys_no_replace BEFORE INSERT ON idempotency_keys
  WHEN EXISTS (SELECT 1 FROM idempotency_keys WHERE principal = NEW.principal AND key = NEW.key)
  BEGIN SELECT RAISE(ABORT, 'ledger is append-only: that idempotency key exists'); END;

CREATE TRIGGER events_after_the_end BEFORE INSERT ON events
  WHEN (SELECT state FROM checkout_states WHERE checkout_id = NEW.checkout_id)
       IN ('completed', 'canceled', 'aborted')
  BEGIN SELECT RAISE(ABORT, 'ledger: that checkout has finished and takes no more events'); END;
