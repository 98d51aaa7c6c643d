#include "gcs_server/http/static_files.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "gcs_server/http/http_errors.h"
#include "gcs_server/http/request_parsing.h"

namespace cartomatic::gcs {
namespace http_internal {
namespace {

namespace fs = std::filesystem;

bool IsWithin(const fs::path& root, const fs::path& candidate) {
  auto r = root.begin();
  auto c = candidate.begin();
  for (; r != root.end(); ++r, ++c) {
    // weakly_canonical keeps a trailing empty element for "dir/": ignore it.
    if (r->empty()) continue;
    if (c == candidate.end() || *r != *c) return false;
  }
  return true;
}

std::optional<std::string> ReadFile(const fs::path& path, size_t max_bytes) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec || size > max_bytes) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string data(static_cast<size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  if (static_cast<size_t>(in.gcount()) != data.size()) return std::nullopt;
  return data;
}

HttpResponse FileResponse(const HttpRequest& request, const fs::path& path, std::string data) {
  HttpResponse response{http::status::ok, request.version()};
  response.set(http::field::content_type, std::string(MimeType(path.filename().string())));
  // The dashboard is rebuilt in place: revalidate instead of caching stale code.
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  response.body() = std::move(data);
  response.prepare_payload();
  return response;
}

}  // namespace

HttpResponse ServeStatic(const HttpRequest& request, const RequestContext& context,
                         std::string_view raw_path) {
  if (request.method() != http::verb::get) return MethodNotAllowed(request, "GET");
  const HttpResponse refused =
      Error(request, http::status::bad_request, "INVALID_ARGUMENT", "path: not allowed");
  if (raw_path.find('\\') != std::string_view::npos ||
      raw_path.find('\0') != std::string_view::npos) {
    return refused;
  }
  const auto decoded = PercentDecode(raw_path, /*plus_is_space=*/false);
  if (!decoded) return refused;
  if (decoded->find('\\') != std::string::npos || decoded->find('\0') != std::string::npos) {
    return refused;
  }
  // Segments are rebuilt one by one, so "//etc/passwd" stays under the root.
  fs::path relative;
  std::string last_segment;
  for (std::string_view segment : SplitPath(*decoded)) {
    if (segment.empty() || segment == ".") continue;
    if (segment == "..") return refused;
    relative /= std::string(segment);
    last_segment = std::string(segment);
  }
  if (context.options.web_root.empty()) return NotFound(request, "no web root configured");

  std::error_code ec;
  const fs::path root = fs::weakly_canonical(context.options.web_root, ec);
  if (ec) return NotFound(request, "web root not found");
  const fs::path index = root / "index.html";
  auto serve = [&](const fs::path& path) -> std::optional<HttpResponse> {
    std::error_code file_ec;
    const fs::path resolved = fs::weakly_canonical(path, file_ec);
    // Symbolic links are resolved first, so a link leading out of the root is refused too.
    if (file_ec || !IsWithin(root, resolved)) return std::nullopt;
    if (!fs::is_regular_file(resolved, file_ec)) return std::nullopt;
    auto data = ReadFile(resolved, context.options.max_static_file_bytes);
    if (!data) return std::nullopt;
    return FileResponse(request, resolved, std::move(*data));
  };
  if (relative.empty()) {
    if (auto response = serve(index)) return std::move(*response);
    return NotFound(request, "no index.html in the web root");
  }
  if (auto response = serve(root / relative)) return std::move(*response);
  // The dashboard routes in the browser (/missions/3): a path without a dot is a
  // page of the single-page app, not a missing asset.
  if (last_segment.find('.') == std::string::npos) {
    if (auto response = serve(index)) return std::move(*response);
  }
  return NotFound(request, "file not found");
}

}  // namespace http_internal

std::string_view MimeType(std::string_view path) {
  const size_t dot = path.rfind('.');
  if (dot == std::string_view::npos) return "application/octet-stream";
  std::string ext(path.substr(dot + 1));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  struct Entry {
    std::string_view ext;
    std::string_view type;
  };
  static constexpr Entry kTypes[] = {
      {"html", "text/html; charset=utf-8"},
      {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"},
      {"mjs", "text/javascript; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},
      {"json", "application/json"},
      {"map", "application/json"},
      {"webmanifest", "application/manifest+json"},
      {"txt", "text/plain; charset=utf-8"},
      {"svg", "image/svg+xml"},
      {"png", "image/png"},
      {"jpg", "image/jpeg"},
      {"jpeg", "image/jpeg"},
      {"gif", "image/gif"},
      {"webp", "image/webp"},
      {"ico", "image/x-icon"},
      {"woff", "font/woff"},
      {"woff2", "font/woff2"},
      {"ttf", "font/ttf"},
      {"wasm", "application/wasm"},
      {"pgm", "image/x-portable-graymap"},
      {"yaml", "application/yaml"},
      {"zip", "application/zip"},
  };
  for (const Entry& entry : kTypes) {
    if (entry.ext == ext) return entry.type;
  }
  return "application/octet-stream";
}

}  // namespace cartomatic::gcs
