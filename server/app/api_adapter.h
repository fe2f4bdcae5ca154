// Adapts the ledger and the lane manager to the HTTP layer's ApiBackend.
#ifndef CHECKOUT_SERVER_APP_API_ADAPTER_H_
#define CHECKOUT_SERVER_APP_API_ADAPTER_H_

#include <filesystem>
#include <string>

#include "app/finished_cache.h"
#include "checkout/event_bus.h"
#include "checkout/lane_manager.h"
#include "http/api_backend.h"
#include "ledger/ledger.h"
#include "plugin_host/plugin_host.h"
#include "replication/shipper.h"

namespace checkout::app {

class ApiAdapter : public http::ApiBackend {
 public:
  /// @pre every reference outlives the adapter.
  ApiAdapter(ledger::Ledger& ledger, runner::LaneManager& lanes, runner::EventBus& bus,
             const host::PluginHost& host, std::filesystem::path artifacts_root, std::string version);

  http::Health health() override;
  std::optional<std::uint64_t> data_version() override { return ledger_.generation(); }
  http::StartResult start_checkout(const http::StartRequest& request) override;
  std::optional<http::Checkout> get_checkout(const std::string& id) override;
  http::CancelResult cancel_checkout(const std::string& id, const std::string& principal) override;
  http::ResumeResult resume_checkout(const std::string& id, const std::string& principal) override;
  std::optional<std::vector<http::Event>> events(const std::string& id, std::int64_t after_seq,
                                                 std::size_t limit) override;
  std::vector<http::CheckoutSummary> list_checkouts(const http::QueryFilter& filter) override;
  std::vector<http::LineItem> ledger_items(const http::QueryFilter& filter) override;
  std::vector<http::Failure> ledger_failures(const http::QueryFilter& filter) override;
  std::vector<http::TotalsRow> ledger_totals_by_day(const http::QueryFilter& filter) override;
  std::vector<http::Lane> lanes() override;
  std::vector<http::PluginInfo> plugins() override;
  std::optional<http::Artifact> artifact(const std::string& id, const std::string& name) override;
  std::string metrics_text() override;
  std::unique_ptr<http::Subscription> subscribe(const http::StreamTopic& topic,
                                                std::function<void(const http::Event&)> on_event) override;

  /// Adds the shipper's lines to /metrics and its lag to health. @pre `s` outlives the adapter.
  void set_replication(const replication::Shipper* s) { shipper_ = s; }

  /// Stable hash of a request body (FNV-1a of its canonical JSON), for Idempotency-Key.
  static std::string request_hash(const nlohmann::json& body);

 private:
  http::StartResult start_checkout_unguarded(const http::StartRequest& request);
  std::optional<http::Checkout> get_checkout_unguarded(const std::string& id);

  ledger::Ledger& ledger_;
  runner::LaneManager& lanes_;
  runner::EventBus& bus_;
  const host::PluginHost& host_;
  std::filesystem::path artifacts_root_;
  std::string version_;
  const replication::Shipper* shipper_ = nullptr;
  FinishedCache finished_{4096};  // a few KB each: a busy store's day of checkouts
};

}  // namespace checkout::app

#endif  // CHECKOUT_SERVER_APP_API_ADAPTER_H_
