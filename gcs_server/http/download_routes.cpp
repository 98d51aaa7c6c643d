#include "gcs_server/http/download_routes.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "gcs_server/http/http_errors.h"
#include "gcs_server/http/json_views.h"
#include "gcs_server/http/request_parsing.h"

namespace cartomatic::gcs::http_internal {
namespace {

constexpr std::array<std::string_view, 13> kDownloads = {
    "map.pgm", "map.yaml", "map.png", "trajectories.json", "coverage.json", "events.json",
    "map3d.ply", "map3d_voxels.ply", "bundle.zip",
    // Issue 15 §3–4.
    "topology.json",
    // Issue 19 §2.
    "mission.mcap",
    // Issue 16 §4.
    "objects.json",
    // Issue 15 §2.
    "walls.geojson"};

// Issue 16 §4: "objects/<digits>.png".
bool IsObjectCropName(std::string_view name) {
  constexpr std::string_view kPrefix = "objects/";
  constexpr std::string_view kSuffix = ".png";
  if (!name.starts_with(kPrefix) || !name.ends_with(kSuffix)) return false;
  const std::string_view digits =
      name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  return !digits.empty() && digits.size() <= 9 &&
         std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string SafeFilename(std::string_view name) {
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_') {
      out.push_back(c);
    }
  }
  return out.empty() ? "download" : out;
}

// A strong validator of a download's bytes (RFC 9110 §8.8.3): FNV-1a 64 of
// the body and its length, quoted. The body is made anew for each request
// (the live map changes), so the tag follows the bytes, not a version.
std::string EntityTag(const std::string& body) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : body) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[48];
  std::snprintf(out, sizeof out, "\"%016llx-%zx\"", static_cast<unsigned long long>(h),
                body.size());
  return out;
}

// If-None-Match (RFC 9110 §13.1.2): "*" or a list of tags, compared weakly
// (a W/ prefix is ignored).
bool NoneMatchHits(std::string_view header, std::string_view tag) {
  size_t start = 0;
  while (start <= header.size()) {
    size_t end = header.find(',', start);
    if (end == std::string_view::npos) end = header.size();
    std::string_view item = header.substr(start, end - start);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front())))
      item.remove_prefix(1);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.back())))
      item.remove_suffix(1);
    if (item.starts_with("W/")) item.remove_prefix(2);
    if (item == "*" || item == tag) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

bool IsDownloadName(std::string_view name) {
  return std::find(kDownloads.begin(), kDownloads.end(), name) != kDownloads.end() ||
         IsObjectCropName(name);
}

HttpResponse HandleDownload(const HttpRequest& request, RequestContext& context, int64_t id,
                            std::string_view name) {
  Backend& backend = context.backend;
  auto download = backend.GetDownload(id, name);
  if (!download.ok()) return Error(request, context, download.status());
  // Every download carries an ETag; a client that sends it back in
  // If-None-Match gets 304 without the body (the dashboard's 3D view polls
  // map3d.ply this way). "no-cache": a cache must revalidate, never reuse.
  const std::string tag = EntityTag(download->body);
  const auto if_none_match = request.find(http::field::if_none_match);
  if (if_none_match != request.end() &&
      NoneMatchHits(std::string_view(if_none_match->value().data(), if_none_match->value().size()),
                    tag)) {
    HttpResponse not_modified{http::status::not_modified, request.version()};
    not_modified.set(http::field::etag, tag);
    not_modified.set(http::field::cache_control, "no-cache");
    not_modified.keep_alive(request.keep_alive());
    not_modified.prepare_payload();
    return not_modified;
  }
  HttpResponse response{http::status::ok, request.version()};
  response.set(http::field::etag, tag);
  response.set(http::field::content_type, download->content_type.empty()
                                              ? "application/octet-stream"
                                              : download->content_type);
  const std::string filename = download->filename.empty()
                                   ? "mission-" + std::to_string(id) + "-" + std::string(name)
                                   : SafeFilename(download->filename);
  response.set(http::field::content_disposition, "attachment; filename=\"" + filename + "\"");
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  response.body() = std::move(download->body);
  response.prepare_payload();
  return response;
}

HttpResponse HandleTiles(const HttpRequest& request, RequestContext& context, int64_t id,
                         std::string_view query) {
  Backend& backend = context.backend;
  const auto params = ParseQuery(query);
  if (!params) {
    return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                 "query: malformed percent-encoding");
  }
  std::optional<Time> until;
  if (auto it = params->find("until"); it != params->end()) {
    double value = 0.0;
    const char* first = it->second.data();
    const char* last = first + it->second.size();
    const auto [end, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || end != last || !std::isfinite(value)) {
      return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                   "query parameter 'until': must be a number of mission seconds, got '" +
                       Excerpt(it->second) + "'");
    }
    until = MissionTimeOfSeconds(value);
  }
  auto tiles = backend.Tiles(id, until);
  if (!tiles.ok()) return Error(request, context, tiles.status());
  HttpResponse response{http::status::ok, request.version()};
  response.set(http::field::content_type, "application/octet-stream");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = TileFrame(id, *tiles);
  response.prepare_payload();
  return response;
}

// Issue 16 §4.
HttpResponse HandleObjects(const HttpRequest& request, RequestContext& context, int64_t id,
                           std::string_view query) {
  const auto params = ParseQuery(query);
  if (!params) {
    return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                 "query: malformed percent-encoding");
  }
  std::optional<uint64_t> since;
  if (auto it = params->find("since"); it != params->end()) {
    uint64_t value = 0;
    const char* first = it->second.data();
    const char* last = first + it->second.size();
    const auto [end, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || end != last) {
      return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                   "query parameter 'since': must be a version number of objects.json, got '" +
                       Excerpt(it->second) + "'");
    }
    since = value;
  }
  auto body = context.backend.ObjectsPoll(id, since);
  if (!body.ok()) return Error(request, context, body.status());
  HttpResponse response{http::status::ok, request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = std::move(body).value();
  response.prepare_payload();
  return response;
}

}  // namespace cartomatic::gcs::http_internal
