#include "checkout/journal.h"

namespace checkout::runner {

ledger::Event Journal::announce(ledger::Event e) {
  if (bus_) bus_->publish(e);
  return e;
}

ledger::Event Journal::event(const std::string& id, const std::string& type, const nlohmann::json& payload) {
  return announce(ledger_.append_event(id, type, payload));
}

ledger::Event Journal::state(const std::string& id, const std::string& state, const std::string& reason) {
  nlohmann::json p{{"state", state}};
  if (!reason.empty()) p["reason"] = reason;
  return event(id, "checkout.state", p);
}

ledger::Event Journal::item(const std::string& id, const ledger::LineItemInput& item) {
  return announce(ledger_.append_line_item(id, item));
}

ledger::Event Journal::failure(const std::string& id, const std::string& kind, const std::string& message,
                               bool needs_attention, const nlohmann::json& details) {
  return announce(ledger_.append_failure(id, kind, message, needs_attention, details));
}

}  // namespace checkout::runner
