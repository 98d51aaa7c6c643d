#include "gcs_server/http/auth_routes.h"

#include <string>
#include <string_view>

#include "gcs_server/http/auth.h"
#include "gcs_server/http/http_errors.h"

namespace cartomatic::gcs {
namespace http_internal {

HttpResponse HandleLogin(const HttpRequest& request, RequestContext& context,
                         const nlohmann::json& body) {
  for (const auto& [key, value] : body.items()) {
    if (key != "token") {
      return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                   "field '" + Excerpt(key) + "': unknown (expected token)");
    }
  }
  const auto it = body.find("token");
  if (it == body.end()) {
    return Error(request, http::status::bad_request, "INVALID_ARGUMENT", "field 'token': required");
  }
  if (!it->is_string()) {
    return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                 "field 'token': must be a string");
  }
  const auto session = context.auth.Login(it->get_ref<const std::string&>());
  if (!session) {
    return Error(request, http::status::unauthorized, "UNAUTHENTICATED", "wrong token");
  }
  HttpResponse response = JsonResponse(request, http::status::ok, {{"ok", true}});
  response.set(http::field::set_cookie, SessionCookie(*session));
  return response;
}

HttpResponse HandleLogout(const HttpRequest& request, RequestContext& context) {
  const auto cookie = request[http::field::cookie];
  if (auto id_value =
          FindCookie(std::string_view(cookie.data(), cookie.size()), kSessionCookieName)) {
    context.auth.Logout(*id_value);
  }
  HttpResponse response = JsonResponse(request, http::status::ok, {{"ok", true}});
  response.set(http::field::set_cookie, ExpiredSessionCookie());
  return response;
}

HttpResponse HandleSession(const HttpRequest& request, RequestContext& context) {
  return JsonResponse(request, http::status::ok,
                      {{"authenticated", Authenticate(request, context.auth).has_value()}});
}

}  // namespace http_internal

std::optional<std::string> Authenticate(const HttpRequest& request, const Authenticator& auth) {
  std::string cookies;
  const auto range = request.equal_range(http::field::cookie);
  for (auto it = range.first; it != range.second; ++it) {
    if (!cookies.empty()) cookies += "; ";
    cookies.append(it->value().data(), it->value().size());
  }
  const auto authorization = request[http::field::authorization];
  return auth.Authenticate(cookies, std::string_view(authorization.data(), authorization.size()));
}

}  // namespace cartomatic::gcs
