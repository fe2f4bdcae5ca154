-- What head office asks of the central ledger. Days are UTC days; money sums
-- follow the store's rule (a void subtracts the voided line's price).

CREATE VIEW sales_by_store_day AS
  SELECT li.store_id, (li.at AT TIME ZONE 'UTC')::date AS day, c.currency,
         count(DISTINCT li.checkout_id) AS checkouts,
         count(*) FILTER (WHERE li.voids_line IS NULL)
           - count(*) FILTER (WHERE li.voids_line IS NOT NULL) AS items,
         coalesce(sum(CASE WHEN li.voids_line IS NULL THEN li.price_cents ELSE -li.price_cents END), 0)
           AS total_cents,
         count(*) FILTER (WHERE li.price_cents IS NULL AND li.voids_line IS NULL) AS unpriced_items
  FROM line_items li JOIN checkouts c ON c.store_id = li.store_id AND c.id = li.checkout_id
  GROUP BY li.store_id, day, c.currency;

CREATE VIEW items_per_gtin AS
  SELECT li.gtin14, max(li.name) AS name, c.currency,
         count(*) FILTER (WHERE li.voids_line IS NULL) AS sold,
         count(*) FILTER (WHERE li.voids_line IS NOT NULL) AS voided,
         count(*) FILTER (WHERE li.voids_line IS NULL)
           - count(*) FILTER (WHERE li.voids_line IS NOT NULL) AS net_items,
         coalesce(sum(CASE WHEN li.voids_line IS NULL THEN li.price_cents ELSE -li.price_cents END), 0)
           AS revenue_cents,
         count(DISTINCT li.store_id) AS stores
  FROM line_items li JOIN checkouts c ON c.store_id = li.store_id AND c.id = li.checkout_id
  GROUP BY li.gtin14, c.currency;

CREATE VIEW failure_classes_per_lane AS
  SELECT f.store_id, c.lane, f.kind, count(*) AS failures,
         count(*) FILTER (WHERE f.needs_attention) AS needs_attention,
         count(DISTINCT f.checkout_id) AS checkouts, min(f.at) AS first_at, max(f.at) AS last_at
  FROM failures f JOIN checkouts c ON c.store_id = f.store_id AND c.id = f.checkout_id
  GROUP BY f.store_id, c.lane, f.kind;

-- Every time a checkout asked for a person, and the next state it left that for
-- (resolved_at NULL: still waiting, or not shipped yet).
CREATE VIEW needs_attention_resolution AS
  SELECT e.store_id, e.lane, e.checkout_id, e.gseq, e.at AS raised_at,
         coalesce(e.payload ->> 'reason', '') AS reason,
         r.at AS resolved_at, r.payload ->> 'state' AS resolved_to,
         r.at - e.at AS time_to_resolution
  FROM events e
  LEFT JOIN LATERAL (
    SELECT x.at, x.payload FROM events x
    WHERE x.store_id = e.store_id AND x.checkout_id = e.checkout_id AND x.seq > e.seq
      AND x.type = 'checkout.state' AND x.payload ->> 'state' <> 'needs_attention'
    ORDER BY x.seq LIMIT 1) r ON true
  WHERE e.type = 'checkout.state' AND e.payload ->> 'state' = 'needs_attention';

-- How far behind each store's copy is, as the central side sees it.
CREATE VIEW store_status AS
  SELECT store_id, last_gseq, last_event_at, batches, updated_at,
         now() - updated_at AS since_last_batch
  FROM store_cursors;

GRANT SELECT ON sales_by_store_day, items_per_gtin, failure_classes_per_lane,
  needs_attention_resolution, store_status TO checkout_reader, checkout_store;
