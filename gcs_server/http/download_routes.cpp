#include "gcs_server/http/download_routes.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "gcs_server/http/http_errors.h"
#include "gcs_server/http/json_views.h"
#include "gcs_server/http/request_parsing.h"

namespace cartomatic::gcs::http_internal {
namespace {

constexpr std::array<std::string_view, 10> kDownloads = {
    "map.pgm",       "map.yaml",     "map.png",   "trajectories.json",
    "coverage.json", "events.json",  "map3d.ply", "map3d_voxels.ply",
    "bundle.zip",    "walls.geojson"};  // Issue 15 §2.

std::string SafeFilename(std::string_view name) {
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_') {
      out.push_back(c);
    }
  }
  return out.empty() ? "download" : out;
}

}  // namespace

bool IsDownloadName(std::string_view name) {
  return std::find(kDownloads.begin(), kDownloads.end(), name) != kDownloads.end();
}

HttpResponse HandleDownload(const HttpRequest& request, RequestContext& context, int64_t id,
                            std::string_view name) {
  Backend& backend = context.backend;
  auto download = backend.GetDownload(id, name);
  if (!download.ok()) return Error(request, context, download.status());
  HttpResponse response{http::status::ok, request.version()};
  response.set(http::field::content_type, download->content_type.empty()
                                              ? "application/octet-stream"
                                              : download->content_type);
  const std::string filename = download->filename.empty()
                                   ? "mission-" + std::to_string(id) + "-" + std::string(name)
                                   : SafeFilename(download->filename);
  response.set(http::field::content_disposition, "attachment; filename=\"" + filename + "\"");
  response.set(http::field::cache_control, "no-store");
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

}  // namespace cartomatic::gcs::http_internal
