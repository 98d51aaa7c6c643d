// Internal to request_handler.cpp: the dashboard's files (web/dist) for every
// path outside /api. (MimeType is public, in request_handler.h.)
#ifndef CARTOMATIC_GCS_SERVER_HTTP_STATIC_FILES_H_
#define CARTOMATIC_GCS_SERVER_HTTP_STATIC_FILES_H_

#include <string_view>

#include "gcs_server/http/request_handler.h"

namespace cartomatic::gcs::http_internal {

// GET of `raw_path` (still percent-encoded) under options.web_root; a path
// without a dot that names no file is a page of the single-page app
// (index.html). Anything leading out of the root is refused.
HttpResponse ServeStatic(const HttpRequest& request, const RequestContext& context,
                         std::string_view raw_path);

}  // namespace cartomatic::gcs::http_internal

#endif  // CARTOMATIC_GCS_SERVER_HTTP_STATIC_FILES_H_
