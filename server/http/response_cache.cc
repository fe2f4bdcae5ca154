#include "http/response_cache.h"

#include <cstdio>

namespace checkout::http {

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : bytes) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

std::string entity_tag(const std::string& body) {
  char tag[20];
  std::snprintf(tag, sizeof tag, "\"%016llx\"", static_cast<unsigned long long>(fnv1a(body)));
  return tag;
}

ResponseCache::ResponseCache(std::size_t capacity) : entries_(capacity) {}

std::shared_ptr<const TaggedBody> ResponseCache::get(const std::string& target,
                                                     std::uint64_t version) {
  std::lock_guard lock(mu_);
  const Entry* e = entries_.find(target);
  return e && e->version == version ? e->body : nullptr;
}

std::shared_ptr<const TaggedBody> ResponseCache::put(const std::string& target,
                                                     std::uint64_t version, std::string body) {
  std::string etag = entity_tag(body);
  auto tagged = std::make_shared<const TaggedBody>(TaggedBody{std::move(body), std::move(etag)});
  std::lock_guard lock(mu_);
  entries_.put(target, Entry{version, tagged});
  return tagged;
}

std::size_t ResponseCache::size() const {
  std::lock_guard lock(mu_);
  return entries_.size();
}

}  // namespace checkout::http
