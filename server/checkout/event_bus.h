// Fan-out of durable ledger events to live subscribers (WebSocket streams).
#ifndef CHECKOUT_SERVER_CHECKOUT_EVENT_BUS_H_
#define CHECKOUT_SERVER_CHECKOUT_EVENT_BUS_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "ledger/ledger.h"

namespace checkout::runner {

/// Subscribers get every event published after they subscribed, for one checkout
/// or for a whole lane. publish() is called only after the event is committed to
/// the ledger, so a subscriber never sees an event a crash could take back.
/// Callbacks run on the publisher's thread and must not block (queue and return).
class EventBus {
 public:
  using Callback = std::function<void(const ledger::Event&)>;

  /// Handle that unsubscribes on destruction; after the destructor returns the
  /// callback is never called again.
  class Subscription {
   public:
    Subscription(EventBus& bus, uint64_t id) : bus_(bus), id_(id) {}
    ~Subscription() { bus_.unsubscribe(id_); }
    Subscription(const Subscription&) = delete;
    Subscription& operator=(const Subscription&) = delete;

   private:
    EventBus& bus_;
    uint64_t id_;
  };

  /// `checkout_id` or `lane` (exactly one non-empty) selects the events.
  std::unique_ptr<Subscription> subscribe(std::string checkout_id, std::string lane, Callback cb);
  void publish(const ledger::Event& e);

 private:
  struct Entry {
    std::string checkout_id, lane;
    Callback cb;
  };
  void unsubscribe(uint64_t id);
  // One mutex serialises publish against unsubscribe, which is what makes the
  // "never called after unsubscribe" promise hold; callbacks are cheap by contract.
  std::mutex mu_;
  uint64_t next_id_ = 1;
  std::map<uint64_t, Entry> subs_;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_EVENT_BUS_H_
