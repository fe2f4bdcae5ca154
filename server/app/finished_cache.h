// A bounded cache of finished checkouts as the API shows them.
#ifndef CHECKOUT_SERVER_APP_FINISHED_CACHE_H_
#define CHECKOUT_SERVER_APP_FINISHED_CACHE_H_

#include <cstddef>
#include <mutex>
#include <optional>
#include <string>

#include "http/api_backend.h"
#include "http/lru_map.h"

namespace checkout::app {

/// Finished checkouts (completed, canceled, aborted) never change: the ledger
/// refuses events for them. So their resource can be served from memory; polling
/// clients (POS terminals, operator pages) then cost no SQL. Least recently used
/// entries go first. Thread-safe.
class FinishedCache {
 public:
  /// @throws std::logic_error when capacity is 0.
  explicit FinishedCache(std::size_t capacity);

  std::optional<http::Checkout> get(const std::string& id);
  /// Keeps `c` when its state is final; anything else is not cached.
  void put(const http::Checkout& c);
  std::size_t size() const;

 private:
  mutable std::mutex mu_;
  http::LruMap<http::Checkout> entries_;
};

}  // namespace checkout::app

#endif  // CHECKOUT_SERVER_APP_FINISHED_CACHE_H_
