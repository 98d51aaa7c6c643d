// Internal to request_handler.cpp and its route files: the one place a Status
// or a refusal becomes an HTTP response (docs/api.md "Errors"), and the JSON
// response every route answers with.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_HTTP_ERRORS_H_
#define CARTOMATIC_GCS_SERVER_HTTP_HTTP_ERRORS_H_

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "gcs_server/http/request_handler.h"
#include "shared/core/status.h"

namespace cartomatic::gcs::http_internal {

// Client-supplied text echoed in an error message is cut short so an error
// body stays small whatever the request held.
std::string Excerpt(std::string_view s);

void LogRequest(const RequestContext& context, const HttpRequest& request, std::string_view what);

HttpResponse JsonResponse(const HttpRequest& request, http::status status,
                          const nlohmann::json& body);

HttpResponse Error(const HttpRequest& request, http::status status, std::string_view code,
                   std::string_view message);

// A Status of the station; a 500 is logged with the request.
HttpResponse Error(const HttpRequest& request, const RequestContext& context, const Status& status);

HttpResponse MethodNotAllowed(const HttpRequest& request, std::string_view allow);

HttpResponse NotFound(const HttpRequest& request, std::string_view what);

}  // namespace cartomatic::gcs::http_internal

#endif  // CARTOMATIC_GCS_SERVER_HTTP_HTTP_ERRORS_H_
