#pragma once

// Writes checkouts into a real SQLite ledger through the Ledger API, the way the
// runner does: state events, line items (some voided, some unpriced), failures.

#include <string>

#include "ledger/ledger.h"

namespace checkout::replication::testing {

/// Appends `n` checkouts to `l` on `lane`; checkout i has (i % 4) + 1 items, every
/// third one a slip failure, every fifth one a void of its first line and a pass
/// through needs_attention. Returns the number of events written.
inline int64_t fill_ledger(ledger::Ledger& l, int n, const std::string& lane = "lane-1",
                           int salt = 0) {
  const char* gtins[] = {"05012345678900", "04006381333931", "08712345678906", "05901234123457"};
  int64_t events = 0;
  for (int i = 0; i < n; ++i) {
    const std::string id =
        l.create_checkout(lane, {{"salt", salt}, {"i", i}}, "EUR", std::nullopt, "");
    ++events;
    l.append_event(id, "checkout.state", {{"state", "running"}});
    ++events;
    const int items = (i % 4) + 1;
    for (int k = 0; k < items; ++k) {
      ledger::LineItemInput li;
      li.gtin14 = gtins[k];
      li.symbology = "EAN-13";
      li.raw_text = std::string(gtins[k]).substr(1);
      if (k != 3) {
        li.name = "item " + std::to_string(k);
        li.price_cents = 100 + 10 * k;
      }
      l.append_line_item(id, li);
      ++events;
    }
    if (i % 3 == 0) {
      l.append_failure(id, "slipped", "the item slipped in the gripper", false, {{"attempt", 1}});
      ++events;
    }
    if (i % 5 == 0) {
      l.append_event(id, "checkout.state", {{"state", "needs_attention"}, {"reason", "two items"}});
      ledger::LineItemInput v;
      v.gtin14 = gtins[0];
      v.symbology = "EAN-13";
      v.raw_text = std::string(gtins[0]).substr(1);
      v.name = "item 0";
      v.price_cents = 100;
      v.voids_line = 1;
      l.append_line_item(id, v);
      l.append_event(id, "checkout.state", {{"state", "running"}});
      events += 3;
    }
    l.append_event(id, "checkout.state", {{"state", "completed"}});
    ++events;
  }
  return events;
}

}  // namespace checkout::replication::testing
