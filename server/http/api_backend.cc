#include "http/api_backend.h"

namespace checkout::http {
namespace {

[[noreturn]] void unavailable(const char* what) {
  throw BackendUnavailable(std::string(what) + " is not available in this server");
}

}  // namespace

StartResult ApiBackend::start_checkout(const StartRequest&) { unavailable("starting checkouts"); }
std::optional<Checkout> ApiBackend::get_checkout(const std::string&) { unavailable("the checkout store"); }
CancelResult ApiBackend::cancel_checkout(const std::string&, const std::string&) { unavailable("cancelling"); }
ResumeResult ApiBackend::resume_checkout(const std::string&, const std::string&) { unavailable("resuming"); }
std::optional<std::vector<Event>> ApiBackend::events(const std::string&, std::int64_t, std::size_t) {
  unavailable("the event log");
}
std::vector<CheckoutSummary> ApiBackend::list_checkouts(const QueryFilter&) { unavailable("the checkout list"); }
std::vector<LineItem> ApiBackend::ledger_items(const QueryFilter&) { unavailable("the ledger"); }
std::vector<Failure> ApiBackend::ledger_failures(const QueryFilter&) { unavailable("the ledger"); }
std::vector<TotalsRow> ApiBackend::ledger_totals_by_day(const QueryFilter&) { unavailable("the ledger"); }
std::vector<Lane> ApiBackend::lanes() { unavailable("the lane manager"); }
std::vector<PluginInfo> ApiBackend::plugins() { unavailable("the plugin list"); }
std::optional<Artifact> ApiBackend::artifact(const std::string&, const std::string&) {
  unavailable("the artifact store");
}
std::string ApiBackend::metrics_text() { return {}; }
std::unique_ptr<Subscription> ApiBackend::subscribe(const StreamTopic&, std::function<void(const Event&)>) {
  unavailable("live streams");
}

}  // namespace checkout::http
