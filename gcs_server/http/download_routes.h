// Internal to request_handler.cpp: a finished mission's files and its map
// tiles (docs/api.md "Downloads", "Tiles"), both authenticated.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_DOWNLOAD_ROUTES_H_
#define CARTOMATIC_GCS_SERVER_HTTP_DOWNLOAD_ROUTES_H_

#include <cstdint>
#include <string_view>

#include "gcs_server/http/request_handler.h"

namespace cartomatic::gcs::http_internal {

// Whether /api/v1/missions/{id}/<name> is a download ("map.pgm", "bundle.zip", ...,
// and an object's crop "objects/<id>.png").
bool IsDownloadName(std::string_view name);

// GET /api/v1/missions/{id}/<name>: the file as an attachment.
HttpResponse HandleDownload(const HttpRequest& request, RequestContext& context, int64_t id,
                            std::string_view name);

// GET /api/v1/missions/{id}/tiles[?until=<mission seconds>]: one binary tile frame.
HttpResponse HandleTiles(const HttpRequest& request, RequestContext& context, int64_t id,
                         std::string_view query);

// Issue 16 §4. GET /api/v1/missions/{id}/objects[?since=<version>]: the
// mission's objects.json, or {"version", "unchanged": true} while the objects
// are still at `since` (the dashboard polls it).
HttpResponse HandleObjects(const HttpRequest& request, RequestContext& context, int64_t id,
                           std::string_view query);

}  // namespace cartomatic::gcs::http_internal

#endif  // CARTOMATIC_GCS_SERVER_HTTP_DOWNLOAD_ROUTES_H_
