#include "gcs_server/http/request_handler.h"

#include <exception>
#include <limits>
#include <vector>

#include "gcs_server/http/auth_routes.h"
#include "gcs_server/http/download_routes.h"
#include "gcs_server/http/http_errors.h"
#include "gcs_server/http/mission_routes.h"
#include "gcs_server/http/request_parsing.h"
#include "gcs_server/http/server.h"
#include "gcs_server/http/static_files.h"

// The router: the target's path picks an API route (method, credentials, body
// and path parameter checked here, in that order) or a static file; the
// routes themselves live in *_routes.cpp and static_files.cpp.
namespace cartomatic::gcs {
namespace {

using http_internal::BadId;
using http_internal::Error;
using http_internal::HandleAbort;
using http_internal::HandleDownload;
using http_internal::HandleFleet;
using http_internal::HandleFloorPlan;
using http_internal::HandleLogin;
using http_internal::HandleLogout;
using http_internal::HandleMission;
using http_internal::HandleMissions;
using http_internal::HandleObjects;
using http_internal::HandlePlacement;
using http_internal::HandlePlacementOutcome;
using http_internal::HandleRobotStop;
using http_internal::HandleSession;
using http_internal::HandleTiles;
using http_internal::IsDownloadName;
using http_internal::JsonResponse;
using http_internal::LogRequest;
using http_internal::MethodAllowed;
using http_internal::MethodNotAllowed;
using http_internal::NotFound;
using http_internal::ParseId;
using http_internal::ParseJsonBody;
using http_internal::ServeStatic;
using http_internal::SplitPath;
using json = nlohmann::json;

constexpr std::string_view kApiPrefix = "/api/v1/";

enum class Endpoint {
  kLogin,
  kLogout,
  kSession,
  kHealth,
  kFleet,
  kMissions,
  kMission,
  kAbort,
  kRobotStop,
  kDownload,
  kTiles,
  kLive,
  kObjects,  // Issue 16 §4.
  // Issue 17 §6: the start dialog.
  kPlacement,
  kPlacementOutcome,
  kFloorPlan,
};

struct Match {
  Endpoint endpoint;
  std::string_view allow;
  std::string_view id;    // Path parameter, unparsed.
  std::string_view name;  // Download name.
};

std::optional<Match> MatchApi(const std::vector<std::string_view>& s) {
  if (s.size() == 1) {
    if (s[0] == "login") return Match{Endpoint::kLogin, "POST", {}, {}};
    if (s[0] == "logout") return Match{Endpoint::kLogout, "POST", {}, {}};
    if (s[0] == "session") return Match{Endpoint::kSession, "GET", {}, {}};
    if (s[0] == "health") return Match{Endpoint::kHealth, "GET", {}, {}};
    if (s[0] == "fleet") return Match{Endpoint::kFleet, "GET", {}, {}};
    if (s[0] == "missions") return Match{Endpoint::kMissions, "GET, POST", {}, {}};
    if (s[0] == "live") return Match{Endpoint::kLive, "GET", {}, {}};
    if (s[0] == "placement") return Match{Endpoint::kPlacement, "GET, POST", {}, {}};
    if (s[0] == "floor_plan.png") return Match{Endpoint::kFloorPlan, "GET", {}, {}};
  } else if (s.size() == 2 && s[0] == "missions" && !s[1].empty()) {
    return Match{Endpoint::kMission, "GET", s[1], {}};
  } else if (s.size() == 3 && !s[1].empty()) {
    if (s[0] == "missions") {
      if (s[2] == "abort") return Match{Endpoint::kAbort, "POST", s[1], {}};
      if (s[2] == "tiles") return Match{Endpoint::kTiles, "GET", s[1], {}};
      if (IsDownloadName(s[2])) {
        return Match{Endpoint::kDownload, "GET", s[1], s[2]};
      }
    } else if (s[0] == "placement" && s[2] == "outcome") {
      return Match{Endpoint::kPlacementOutcome, "POST", s[1], {}};
    } else if (s[0] == "robots" && s[2] == "stop") {
      return Match{Endpoint::kRobotStop, "POST", s[1], {}};
    }
    if (s[0] == "missions" && s[2] == "objects") {  // Issue 16 §4: the dashboard's poll.
      return Match{Endpoint::kObjects, "GET", s[1], {}};
    }
  } else if (s.size() == 4 && s[0] == "missions" && !s[1].empty() && s[2] == "objects") {
    // Issue 16 §4: an object's crop, "objects/<id>.png" (both segments, one view).
    const std::string_view name(s[2].data(),
                                static_cast<size_t>(s[3].data() + s[3].size() - s[2].data()));
    if (IsDownloadName(name)) return Match{Endpoint::kDownload, "GET", s[1], name};
  }
  return std::nullopt;
}

bool IsOpen(Endpoint endpoint) {
  // docs/api.md: session and health are open; login/logout are how one gets
  // (or drops) credentials. Everything else needs them.
  return endpoint == Endpoint::kLogin || endpoint == Endpoint::kLogout ||
         endpoint == Endpoint::kSession || endpoint == Endpoint::kHealth;
}

HttpResponse RouteApi(const HttpRequest& request, RequestContext& context, std::string_view path,
                      std::string_view query) {
  const auto match = MatchApi(SplitPath(path.substr(kApiPrefix.size())));
  if (!match) return NotFound(request, "no such route");
  if (!MethodAllowed(request, match->allow)) return MethodNotAllowed(request, match->allow);

  std::optional<std::string> who;
  if (!IsOpen(match->endpoint)) {
    // A bearer token is a guess like a login (issue 18): throttled alike.
    const bool bearer = request.find(http::field::authorization) != request.end();
    if (bearer) {
      if (auto refused = http_internal::Throttled(request, context)) return *refused;
    }
    who = Authenticate(request, context.auth);
    if (!who && bearer) http_internal::RecordWrongToken(context, "bearer");
    if (!who) {
      return Error(request, http::status::unauthorized, "UNAUTHENTICATED",
                   "log in (POST /api/v1/login) or send 'Authorization: Bearer <token>'");
    }
  }
  const bool is_post = request.method() == http::verb::post;
  if (is_post) {
    // Every mutating request (login included) from a browser carries Origin;
    // one from another site is refused (issue 18: SameSite was the only CSRF
    // guard). No Origin: a non-browser client, which still needs the token.
    const auto origin = request[http::field::origin];
    const auto host = request[http::field::host];
    if (!OriginAllowed(std::string_view(origin.data(), origin.size()),
                       std::string_view(host.data(), host.size()),
                       context.options.extra_allowed_origins)) {
      LogRequest(context, request, "origin refused: " + std::string(origin.substr(0, 100)));
      return Error(request, http::status::forbidden, "PERMISSION_DENIED", "origin not allowed");
    }
  }
  Result<json> body = json::object();
  if (is_post) {
    body = ParseJsonBody(request);
    if (!body.ok()) return Error(request, context, body.status());
    // docs/api.md: unknown fields are refused. Logout, abort and stop take none
    // (login and missions name theirs in their own parsers).
    const bool takes_fields =
        match->endpoint == Endpoint::kLogin || match->endpoint == Endpoint::kMissions ||
        match->endpoint == Endpoint::kPlacement || match->endpoint == Endpoint::kPlacementOutcome;
    if (!takes_fields && !body->empty()) {
      return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                   "field '" + http_internal::Excerpt(body->begin().key()) +
                       "': unknown (this request takes no fields)");
    }
  }
  std::optional<int64_t> id;
  if (!match->id.empty()) {
    const int64_t min = match->endpoint == Endpoint::kRobotStop ? 0 : 1;
    const int64_t max = match->endpoint == Endpoint::kRobotStop ? std::numeric_limits<int>::max()
                        : match->endpoint == Endpoint::kPlacementOutcome
                            ? int64_t{std::numeric_limits<uint32_t>::max()}
                            : std::numeric_limits<int64_t>::max();
    id = ParseId(match->id, min, max);
    if (!id) return BadId(request, match->id, min);
  }

  switch (match->endpoint) {
    case Endpoint::kLogin:
      return HandleLogin(request, context, *body);
    case Endpoint::kLogout:
      return HandleLogout(request, context);
    case Endpoint::kSession:
      return HandleSession(request, context);
    case Endpoint::kHealth:
      return JsonResponse(request, http::status::ok,
                          {{"ok", true}, {"version", context.options.version}});
    case Endpoint::kFleet:
      return HandleFleet(request, context);
    case Endpoint::kMissions:
      return HandleMissions(request, context, is_post, *body, *who);
    case Endpoint::kMission:
      return HandleMission(request, context, *id);
    case Endpoint::kAbort:
      return HandleAbort(request, context, *id, *who);
    case Endpoint::kRobotStop:
      return HandleRobotStop(request, context, *id, *who);
    case Endpoint::kDownload:
      return HandleDownload(request, context, *id, match->name);
    case Endpoint::kTiles:
      return HandleTiles(request, context, *id, query);
    case Endpoint::kObjects:
      return HandleObjects(request, context, *id, query);
    case Endpoint::kPlacement:
      return HandlePlacement(request, context, is_post, *body, *who);
    case Endpoint::kPlacementOutcome:
      return HandlePlacementOutcome(request, context, *id, *body, *who);
    case Endpoint::kFloorPlan:
      return HandleFloorPlan(request, context);
    case Endpoint::kLive:
      // The server upgrades /api/v1/live before it reaches here.
      return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                   "/api/v1/live needs a WebSocket upgrade");
  }
  return Error(request, context, InternalError("unhandled route"));
}

HttpResponse Route(const HttpRequest& request, RequestContext& context) {
  if (request.body().size() > context.options.max_body_bytes) {
    return Error(request, http::status::payload_too_large, "PAYLOAD_TOO_LARGE",
                 "body over " + std::to_string(context.options.max_body_bytes) + " bytes");
  }
  const std::string_view target(request.target().data(), request.target().size());
  // Origin-form only: "http://host/x" (absolute-form) and "*" are not for us.
  if (target.empty() || target.front() != '/') {
    return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                 "request target must be a path starting with '/'");
  }
  const size_t question = target.find('?');
  const std::string_view path = target.substr(0, question);
  const std::string_view query =
      question == std::string_view::npos ? std::string_view() : target.substr(question + 1);
  if (path.rfind(kApiPrefix, 0) == 0) return RouteApi(request, context, path, query);
  if (path == "/api" || path.rfind("/api/", 0) == 0) return NotFound(request, "no such route");
  return ServeStatic(request, context, path);
}

}  // namespace

HttpResponse HandleRequest(const HttpRequest& request, RequestContext& context) {
  try {
    return Route(request, context);
  } catch (const std::exception& e) {
    LogRequest(context, request, std::string("exception: ") + e.what());
  } catch (...) {
    LogRequest(context, request, "unknown exception");
  }
  return MakeErrorResponse(request.version(), false, http::status::internal_server_error,
                           "INTERNAL", "internal error (logged)");
}

}  // namespace cartomatic::gcs
