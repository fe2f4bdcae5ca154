#include "checkout/event_bus.h"

namespace checkout::runner {

std::unique_ptr<EventBus::Subscription> EventBus::subscribe(std::string checkout_id, std::string lane,
                                                             Callback cb) {
  std::lock_guard lock(mu_);
  const uint64_t id = next_id_++;
  subs_.emplace(id, Entry{std::move(checkout_id), std::move(lane), std::move(cb)});
  return std::make_unique<Subscription>(*this, id);
}

void EventBus::publish(const ledger::Event& e) {
  std::lock_guard lock(mu_);
  for (auto& [id, s] : subs_) {
    if ((!s.checkout_id.empty() && s.checkout_id == e.checkout_id) || (!s.lane.empty() && s.lane == e.lane))
      s.cb(e);
  }
}

void EventBus::unsubscribe(uint64_t id) {
  std::lock_guard lock(mu_);
  subs_.erase(id);
}

}  // namespace checkout::runner
