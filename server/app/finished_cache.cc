#include "app/finished_cache.h"

#include "ledger/ledger.h"

namespace checkout::app {

FinishedCache::FinishedCache(std::size_t capacity) : entries_(capacity) {}

std::optional<http::Checkout> FinishedCache::get(const std::string& id) {
  std::lock_guard lock(mu_);
  const http::Checkout* c = entries_.find(id);
  if (!c) return std::nullopt;
  return *c;
}

void FinishedCache::put(const http::Checkout& c) {
  if (!ledger::is_terminal_state(c.state)) return;
  std::lock_guard lock(mu_);
  if (!entries_.find(c.id)) entries_.put(c.id, c);
}

std::size_t FinishedCache::size() const {
  std::lock_guard lock(mu_);
  return entries_.size();
}

}  // namespace checkout::app
