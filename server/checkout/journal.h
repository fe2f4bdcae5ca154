// Writes a checkout's steps to the ledger, then announces them: the one path by
// which the runner records anything.
#ifndef CHECKOUT_SERVER_CHECKOUT_JOURNAL_H_
#define CHECKOUT_SERVER_CHECKOUT_JOURNAL_H_

#include <string>

#include "checkout/event_bus.h"
#include "ledger/ledger.h"

namespace checkout::runner {

class Journal {
 public:
  Journal(ledger::Ledger& ledger, EventBus* bus) : ledger_(ledger), bus_(bus) {}

  /// Each call commits first and publishes after: "written before it is announced".
  /// @throws ledger::LedgerError when the write fails (nothing is announced then).
  ledger::Event event(const std::string& checkout_id, const std::string& type, const nlohmann::json& payload);
  ledger::Event state(const std::string& checkout_id, const std::string& state, const std::string& reason = "");
  ledger::Event item(const std::string& checkout_id, const ledger::LineItemInput& item);
  ledger::Event failure(const std::string& checkout_id, const std::string& kind, const std::string& message,
                        bool needs_attention, const nlohmann::json& details = nlohmann::json::object());

  ledger::Ledger& ledger() { return ledger_; }

 private:
  ledger::Event announce(ledger::Event e);
  ledger::Ledger& ledger_;
  EventBus* bus_;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_JOURNAL_H_
