#include "http/static_files.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace checkout::http {

StaticFiles::StaticFiles(std::filesystem::path root) {
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec))
    throw std::invalid_argument("web_root '" + root.string() + "' is not a directory");
  root_ = std::filesystem::canonical(root);
}

std::string StaticFiles::content_type_for(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

std::optional<StaticFile> StaticFiles::get(std::string_view url_path) const {
  std::string rel(url_path);
  while (!rel.empty() && rel.front() == '/') rel.erase(rel.begin());
  if (rel.empty()) rel = "index.html";
  const std::filesystem::path relative(rel);
  for (const auto& part : relative) {
    if (part == ".." || part == ".") return std::nullopt;
  }
  std::error_code ec;
  const std::filesystem::path full = std::filesystem::weakly_canonical(root_ / relative, ec);
  if (ec) return std::nullopt;
  // After resolving symlinks the file must still be under the root.
  const auto [root_end, _] = std::mismatch(root_.begin(), root_.end(), full.begin(), full.end());
  if (root_end != root_.end()) return std::nullopt;
  if (!std::filesystem::is_regular_file(full, ec)) return std::nullopt;
  std::ifstream in(full, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return StaticFile{content_type_for(full), bytes.str()};
}

}  // namespace checkout::http
