// Internal to request_handler.cpp: the open routes that give, drop and report
// credentials (docs/api.md "Authentication"). (Authenticate is public, in
// request_handler.h.)
#ifndef CARTOMATIC_GCS_SERVER_HTTP_AUTH_ROUTES_H_
#define CARTOMATIC_GCS_SERVER_HTTP_AUTH_ROUTES_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "gcs_server/http/request_handler.h"

namespace cartomatic::gcs::http_internal {

// POST /api/v1/login {"token": ...}: a session cookie for the right token.
HttpResponse HandleLogin(const HttpRequest& request, RequestContext& context,
                         const nlohmann::json& body);

// POST /api/v1/logout: drops the session of the cookie, if any, and expires it.
HttpResponse HandleLogout(const HttpRequest& request, RequestContext& context);

// Issue 18: 429 RESOURCE_EXHAUSTED with Retry-After while the client's
// address (or every client) must wait after wrong tokens; nullopt otherwise.
std::optional<HttpResponse> Throttled(const HttpRequest& request, RequestContext& context);
// A wrong token (`how`: "login", "bearer") from the request's address: into
// the throttle and the backend's security events.
void RecordWrongToken(RequestContext& context, std::string_view how);

// GET /api/v1/session: {"authenticated": bool}.
HttpResponse HandleSession(const HttpRequest& request, RequestContext& context);

}  // namespace cartomatic::gcs::http_internal

#endif  // CARTOMATIC_GCS_SERVER_HTTP_AUTH_ROUTES_H_
