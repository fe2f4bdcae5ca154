// A bounded cache of finished checkouts as the API shows them.
#ifndef CHECKOUT_SERVER_APP_FINISHED_CACHE_H_
#define CHECKOUT_SERVER_APP_FINISHED_CACHE_H_

#include <cstddef>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "http/api_backend.h"

namespace checkout::app {

/// Finished checkouts (completed, canceled, aborted) never change: the ledger
/// refuses events for them. So their resource can be served from memory; polling
/// clients (POS terminals, operator pages) then cost no SQL. Least recently used
/// entries go first. Thread-safe.
class FinishedCache {
 public:
  /// @pre capacity >= 1.
  explicit FinishedCache(std::size_t capacity);

  std::optional<http::Checkout> get(const std::string& id);
  /// Keeps `c` when its state is final; anything else is not cached.
  void put(const http::Checkout& c);
  std::size_t size() const;

 private:
  using Order = std::list<std::string>;  // most recently used first
  struct Entry {
    http::Checkout checkout;
    Order::iterator position;
  };
  const std::size_t capacity_;
  mutable std::mutex mu_;
  Order order_;
  std::unordered_map<std::string, Entry> entries_;
};

}  // namespace checkout::app

#endif  // CHECKOUT_SERVER_APP_FINISHED_CACHE_H_
