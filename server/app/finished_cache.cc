#include "app/finished_cache.h"

#include <stdexcept>

#include "ledger/ledger.h"

namespace checkout::app {

FinishedCache::FinishedCache(std::size_t capacity) : capacity_(capacity) {
  if (capacity == 0) throw std::logic_error("FinishedCache needs a capacity of at least 1");
}

std::optional<http::Checkout> FinishedCache::get(const std::string& id) {
  std::lock_guard lock(mu_);
  auto it = entries_.find(id);
  if (it == entries_.end()) return std::nullopt;
  order_.splice(order_.begin(), order_, it->second.position);
  return it->second.checkout;
}

void FinishedCache::put(const http::Checkout& c) {
  if (!ledger::is_terminal_state(c.state)) return;
  std::lock_guard lock(mu_);
  if (entries_.count(c.id)) return;
  order_.push_front(c.id);
  entries_.emplace(c.id, Entry{c, order_.begin()});
  if (entries_.size() > capacity_) {
    entries_.erase(order_.back());
    order_.pop_back();
  }
}

std::size_t FinishedCache::size() const {
  std::lock_guard lock(mu_);
  return entries_.size();
}

}  // namespace checkout::app
