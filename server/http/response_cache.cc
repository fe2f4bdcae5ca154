#include "http/response_cache.h"

#include <cstdio>
#include <stdexcept>

namespace checkout::http {

std::string entity_tag(const std::string& body) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : body) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char tag[20];
  std::snprintf(tag, sizeof tag, "\"%016llx\"", static_cast<unsigned long long>(h));
  return tag;
}

ResponseCache::ResponseCache(std::size_t capacity) : capacity_(capacity) {
  if (capacity == 0) throw std::logic_error("ResponseCache needs a capacity of at least 1");
}

std::shared_ptr<const TaggedBody> ResponseCache::get(const std::string& target,
                                                     std::uint64_t version) {
  std::lock_guard lock(mu_);
  auto it = entries_.find(target);
  if (it == entries_.end() || it->second.version != version) return nullptr;
  order_.splice(order_.begin(), order_, it->second.position);
  return it->second.body;
}

std::shared_ptr<const TaggedBody> ResponseCache::put(const std::string& target,
                                                     std::uint64_t version, std::string body) {
  auto tagged = std::make_shared<const TaggedBody>(TaggedBody{body, entity_tag(body)});
  std::lock_guard lock(mu_);
  if (auto it = entries_.find(target); it != entries_.end()) {
    it->second.version = version;
    it->second.body = tagged;
    order_.splice(order_.begin(), order_, it->second.position);
    return tagged;
  }
  order_.push_front(target);
  entries_.emplace(target, Entry{version, tagged, order_.begin()});
  if (entries_.size() > capacity_) {
    entries_.erase(order_.back());
    order_.pop_back();
  }
  return tagged;
}

std::size_t ResponseCache::size() const {
  std::lock_guard lock(mu_);
  return entries_.size();
}

}  // namespace checkout::http
