#pragma once

/// @file
/// A bounded map that forgets its least recently used entry first; the storage
/// under checkoutd's caches of API representations. Not thread-safe: each cache
/// guards its map with its own mutex.

#include <cstddef>
#include <list>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace checkout::http {

template <class V>
class LruMap {
 public:
  /// @throws std::logic_error when capacity is 0.
  explicit LruMap(std::size_t capacity) : capacity_(capacity) {
    if (capacity == 0) throw std::logic_error("an LRU map needs a capacity of at least 1");
  }

  /// The value of `key`, now the most recently used; null when absent.
  V* find(const std::string& key) {
    auto it = entries_.find(key);
    if (it == entries_.end()) return nullptr;
    order_.splice(order_.begin(), order_, it->second.second);
    return &it->second.first;
  }

  /// Sets `key` to `value` as the most recently used entry, dropping the least
  /// recently used one when the map is over its capacity.
  void put(const std::string& key, V value) {
    if (V* v = find(key)) {
      *v = std::move(value);
      return;
    }
    order_.push_front(key);
    entries_.emplace(key, std::make_pair(std::move(value), order_.begin()));
    if (entries_.size() > capacity_) {
      entries_.erase(order_.back());
      order_.pop_back();
    }
  }

  std::size_t size() const { return entries_.size(); }

 private:
  using Order = std::list<std::string>;  // most recently used first
  const std::size_t capacity_;
  Order order_;
  std::unordered_map<std::string, std::pair<V, Order::iterator>> entries_;
};

}  // namespace checkout::http
