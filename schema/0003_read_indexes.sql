-- Indexes for the reads the API serves most (issue 15): every per-checkout read
-- and every ledger filter is a search of an index, never a scan of a table.
-- (line_items by checkout: the UNIQUE (checkout_id, line_no) index; events by
-- checkout: UNIQUE (checkout_id, seq).)

-- GET /v1/checkouts/{id} lists the checkout's failures.
CREATE INDEX failures_by_checkout ON failures (checkout_id, id);
-- The state view finds the newest checkout.state event of a checkout.
CREATE INDEX events_by_checkout_type ON events (checkout_id, type, seq);
