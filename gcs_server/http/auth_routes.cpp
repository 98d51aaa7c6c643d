#include "gcs_server/http/auth_routes.h"

#include <chrono>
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
  if (std::optional<HttpResponse> refused = Throttled(request, context)) return *refused;
  const auto session = context.auth.Login(it->get_ref<const std::string&>());
  if (!session) {
    RecordWrongToken(context, "login");
    return Error(request, http::status::unauthorized, "UNAUTHENTICATED", "wrong token");
  }
  context.auth.throttle().RecordSuccess(PeerAddress(context.peer));
  HttpResponse response = JsonResponse(request, http::status::ok, {{"ok", true}});
  response.set(http::field::set_cookie, SessionCookie(*session));
  return response;
}

std::optional<HttpResponse> Throttled(const HttpRequest& request, RequestContext& context) {
  const ThrottleVerdict verdict =
      context.auth.throttle().Check(PeerAddress(context.peer), std::chrono::steady_clock::now());
  if (verdict.allowed) return std::nullopt;
  const auto seconds = (verdict.retry_after.count() + 999) / 1000;
  HttpResponse response =
      Error(request, http::status::too_many_requests, "RESOURCE_EXHAUSTED",
            std::string(verdict.global ? "too many wrong tokens from all clients"
                                       : "too many wrong tokens from this address") +
                "; retry in " + std::to_string(seconds) + " s");
  response.set(http::field::retry_after, std::to_string(seconds));
  return response;
}

void RecordWrongToken(RequestContext& context, std::string_view how) {
  const std::string address = PeerAddress(context.peer);
  const FailureRecord r =
      context.auth.throttle().RecordFailure(address, std::chrono::steady_clock::now());
  // Every failure while still free, then one per wait (each wait is one
  // attempt): bounded by the throttle itself. Never the token tried.
  std::string message = "wrong token (" + std::string(how) + ") from " + address + ", " +
                        std::to_string(r.consecutive) + " in a row";
  if (r.next_wait.count() > 0) {
    message += "; next attempt in " + std::to_string((r.next_wait.count() + 999) / 1000) + " s";
  }
  context.backend.RecordSecurityEvent(message);
  if (r.global_bound_reached) {
    context.backend.RecordSecurityEvent(
        "wrong tokens from all clients over the limit: logins refused for up to a minute");
  }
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
