#pragma once

/// @file
/// Bodies of GET responses kept while the data under them is unchanged
/// (checkout_http; fnv1a also fingerprints request bodies in the app).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "http/lru_map.h"

namespace checkout::http {

/// A response body and its strong entity tag.
struct TaggedBody {
  std::string body;
  std::string etag;  ///< quoted, e.g. "\"3f2a...\""
};

/// FNV-1a (64 bit) of `bytes`: a fast, stable hash (the same on every build and
/// machine), for tags and request fingerprints, not for security.
std::uint64_t fnv1a(std::string_view bytes);

/// The tag of a body: FNV-1a (64 bit) of its bytes, quoted. It changes exactly
/// when the representation does (new data, or another server's JSON shape).
std::string entity_tag(const std::string& body);

/// Keyed by the request target (path and query) and stamped with the backend's
/// data version at the time of the read: an entry answers identical requests
/// until the version moves. The version is read before the data, so an entry's
/// data is never older than its stamp. Least recently used entries go first.
/// Thread-safe.
class ResponseCache {
 public:
  /// @throws std::logic_error when capacity is 0.
  explicit ResponseCache(std::size_t capacity);

  /// The entry for `target` made at `version`, or null.
  std::shared_ptr<const TaggedBody> get(const std::string& target, std::uint64_t version);
  /// Stores `body` for `target` at `version` and returns it tagged.
  std::shared_ptr<const TaggedBody> put(const std::string& target, std::uint64_t version,
                                        std::string body);
  std::size_t size() const;

 private:
  struct Entry {
    std::uint64_t version;
    std::shared_ptr<const TaggedBody> body;
  };
  mutable std::mutex mu_;
  LruMap<Entry> entries_;
};

}  // namespace checkout::http
