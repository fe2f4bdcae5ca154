#pragma once

/// @file
/// The web page's files, served read-only from one folder.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace checkout::http {

/// A file to send.
struct StaticFile {
  std::string content_type;
  std::string bytes;
};

/// Serves files below a root folder; never anything outside it.
class StaticFiles {
 public:
  /// @throws std::invalid_argument if `root` is not a directory (names the path).
  explicit StaticFiles(std::filesystem::path root);

  /// The file for a decoded URL path ("/" -> index.html), or nullopt when it does
  /// not exist, is not a regular file, or the path would leave the root
  /// (dot segments, symlinks pointing outside).
  std::optional<StaticFile> get(std::string_view url_path) const;

  /// Content type by file extension (text/html; charset=utf-8, ...).
  static std::string content_type_for(const std::filesystem::path& file);

 private:
  std::filesystem::path root_;  // canonical
};

}  // namespace checkout::http
