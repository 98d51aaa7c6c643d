#include "gcs_server/http/request_handler.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <system_error>
#include <vector>

#include "gcs_server/http/json_views.h"

namespace cartomatic::gcs {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::string_view kApiPrefix = "/api/v1/";
constexpr int kMaxRobots = 64;                      // station_types.h StartMissionRequest::robots.
constexpr double kMaxTimeLimitS = 7 * 24 * 3600.0;  // A week: anything longer is a typo.
constexpr size_t kMaxStrategyLength = 64;

constexpr std::array<std::string_view, 7> kDownloads = {
    "map.pgm",       "map.yaml",    "map.png",   "trajectories.json",
    "coverage.json", "events.json", "bundle.zip"};

// Client-supplied text echoed in an error message is cut short so an error
// body stays small whatever the request held.
std::string Excerpt(std::string_view s) {
  constexpr size_t kMax = 64;
  if (s.size() <= kMax) return std::string(s);
  return std::string(s.substr(0, kMax)) + "...";
}

void LogRequest(const RequestContext& context, const HttpRequest& request, std::string_view what) {
  std::fprintf(stderr, "gcs-server: %s %s from %s: %.*s\n",
               std::string(request.method_string()).c_str(),
               Excerpt(std::string_view(request.target().data(), request.target().size())).c_str(),
               context.peer.c_str(), static_cast<int>(what.size()), what.data());
}

HttpResponse JsonResponse(const HttpRequest& request, http::status status, const json& body) {
  HttpResponse response{status, request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  response.body() = DumpJson(body);
  response.prepare_payload();
  return response;
}

HttpResponse Error(const HttpRequest& request, http::status status, std::string_view code,
                   std::string_view message) {
  return MakeErrorResponse(request.version(), request.keep_alive(), status, code, message);
}

HttpResponse Error(const HttpRequest& request, const RequestContext& context,
                   const Status& status) {
  if (HttpErrorFor(status.code()).status == http::status::internal_server_error) {
    LogRequest(context, request, status.ToString());
  }
  return MakeErrorResponse(request.version(), request.keep_alive(), status);
}

HttpResponse MethodNotAllowed(const HttpRequest& request, std::string_view allow) {
  HttpResponse response = Error(
      request, http::status::method_not_allowed, "METHOD_NOT_ALLOWED",
      "method " + std::string(request.method_string()) + " not allowed; use " + std::string(allow));
  response.set(http::field::allow, std::string(allow));
  return response;
}

HttpResponse NotFound(const HttpRequest& request, std::string_view what) {
  return Error(request, http::status::not_found, "NOT_FOUND", what);
}

bool MethodAllowed(const HttpRequest& request, std::string_view allow) {
  const std::string_view method(request.method_string().data(), request.method_string().size());
  size_t start = 0;
  while (start < allow.size()) {
    size_t end = allow.find(',', start);
    if (end == std::string_view::npos) end = allow.size();
    std::string_view item = allow.substr(start, end - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    if (item == method && request.method() != http::verb::unknown) return true;
    start = end + 1;
  }
  return false;
}

std::vector<std::string_view> SplitPath(std::string_view path) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (;;) {
    const size_t slash = path.find('/', start);
    out.push_back(path.substr(start, slash == std::string_view::npos ? path.npos : slash - start));
    if (slash == std::string_view::npos) return out;
    start = slash + 1;
  }
}

// Decimal digits only (no sign, no spaces) in [min, max].
std::optional<int64_t> ParseId(std::string_view text, int64_t min, int64_t max) {
  if (text.empty() || text.size() > 18) return std::nullopt;
  int64_t value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + (c - '0');
  }
  if (value < min || value > max) return std::nullopt;
  return value;
}

HttpResponse BadId(const HttpRequest& request, std::string_view text, int64_t min) {
  return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
               "path parameter 'id': must be an integer >= " + std::to_string(min) + ", got '" +
                   Excerpt(text) + "'");
}

bool IsJsonContentType(std::string_view value) {
  const size_t semi = value.find(';');
  std::string_view media = value.substr(0, semi);
  while (!media.empty() && std::isspace(static_cast<unsigned char>(media.front()))) {
    media.remove_prefix(1);
  }
  while (!media.empty() && std::isspace(static_cast<unsigned char>(media.back()))) {
    media.remove_suffix(1);
  }
  constexpr std::string_view kJson = "application/json";
  if (media.size() != kJson.size()) return false;
  for (size_t i = 0; i < media.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(media[i])) != kJson[i]) return false;
  }
  return true;
}

// The JSON object of a POST body: an empty body is {} (every field of the
// routes is optional or reported as missing by name).
Result<json> ParseJsonBody(const HttpRequest& request) {
  const std::string& body = request.body();
  if (body.empty()) return json::object();
  const auto content_type = request[http::field::content_type];
  if (!IsJsonContentType(std::string_view(content_type.data(), content_type.size()))) {
    return InvalidArgumentError(
        "header 'Content-Type': must be application/json, got '" +
        Excerpt(std::string_view(content_type.data(), content_type.size())) + "'");
  }
  json value;
  try {
    value = json::parse(body);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " tag: it means nothing to a client.
    if (const size_t bracket = what.find("] ");
        what.rfind("[json.", 0) == 0 && bracket != what.npos) {
      what.erase(0, bracket + 2);
    }
    return InvalidArgumentError("body: malformed JSON: " + what);
  }
  if (!value.is_object()) return InvalidArgumentError("body: must be a JSON object");
  return value;
}

// Reads an integer JSON value whatever nlohmann's internal signedness.
std::optional<int64_t> JsonInteger(const json& value) {
  if (value.is_number_unsigned()) {
    const uint64_t u = value.get<uint64_t>();
    if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) return std::nullopt;
    return static_cast<int64_t>(u);
  }
  if (value.is_number_integer()) return value.get<int64_t>();
  return std::nullopt;
}

Result<StartMissionRequest> ParseStartMission(const json& body) {
  StartMissionRequest out;
  for (const auto& [key, value] : body.items()) {
    const std::string field = "field '" + Excerpt(key) + "': ";
    if (key == "robots") {
      if (value.is_null()) continue;  // Same as absent: every live robot.
      const auto n = JsonInteger(value);
      if (!n || *n < 1 || *n > kMaxRobots) {
        return InvalidArgumentError(field + "must be an integer 1.." + std::to_string(kMaxRobots));
      }
      out.robots = static_cast<int>(*n);
    } else if (key == "time_limit_s") {
      if (value.is_null()) continue;
      if (!value.is_number() || !(value.get<double>() > 0.0) ||
          !(value.get<double>() <= kMaxTimeLimitS)) {
        return InvalidArgumentError(field + "must be a number of seconds in (0, 604800]");
      }
      // Rounded up: any positive limit stays positive on the clock's grid.
      out.time_limit =
          std::chrono::ceil<Duration>(std::chrono::duration<double>(value.get<double>()));
    } else if (key == "strategy") {
      if (value.is_null()) continue;
      if (!value.is_string()) return InvalidArgumentError(field + "must be a string");
      const std::string& s = value.get_ref<const std::string&>();
      const bool name_like = std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
      });
      if (s.size() > kMaxStrategyLength || !name_like) {
        return InvalidArgumentError(field +
                                    "must be a name of letters, digits, '_' or '-' (at most 64)");
      }
      out.strategy = s;
    } else {
      return InvalidArgumentError(field + "unknown (expected robots, time_limit_s, strategy)");
    }
  }
  return out;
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

// ---------------------------------------------------------------------------
// Static files.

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

// ---------------------------------------------------------------------------
// API routes.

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
  } else if (s.size() == 2 && s[0] == "missions" && !s[1].empty()) {
    return Match{Endpoint::kMission, "GET", s[1], {}};
  } else if (s.size() == 3 && !s[1].empty()) {
    if (s[0] == "missions") {
      if (s[2] == "abort") return Match{Endpoint::kAbort, "POST", s[1], {}};
      if (s[2] == "tiles") return Match{Endpoint::kTiles, "GET", s[1], {}};
      if (std::find(kDownloads.begin(), kDownloads.end(), s[2]) != kDownloads.end()) {
        return Match{Endpoint::kDownload, "GET", s[1], s[2]};
      }
    } else if (s[0] == "robots" && s[2] == "stop") {
      return Match{Endpoint::kRobotStop, "POST", s[1], {}};
    }
  }
  return std::nullopt;
}

bool IsOpen(Endpoint endpoint) {
  // docs/api.md: session and health are open; login/logout are how one gets
  // (or drops) credentials. Everything else needs them.
  return endpoint == Endpoint::kLogin || endpoint == Endpoint::kLogout ||
         endpoint == Endpoint::kSession || endpoint == Endpoint::kHealth;
}

HttpResponse FromResult(const HttpRequest& request, const RequestContext& context,
                        const Result<MissionInfo>& result,
                        http::status ok_status = http::status::ok) {
  if (!result.ok()) return Error(request, context, result.status());
  return JsonResponse(request, ok_status, MissionJson(*result));
}

// Mission seconds of a query parameter as mission-clock time; beyond any
// mission (a typo, 1e300) it saturates instead of overflowing the clock.
Time MissionTimeOfSeconds(double seconds) {
  constexpr double kLimit = 1.0e12;  // ~31700 years.
  const double clamped = std::clamp(seconds, -kLimit, kLimit);
  return Time(std::chrono::round<Duration>(std::chrono::duration<double>(clamped)));
}

HttpResponse RouteApi(const HttpRequest& request, RequestContext& context, std::string_view path,
                      std::string_view query) {
  const auto match = MatchApi(SplitPath(path.substr(kApiPrefix.size())));
  if (!match) return NotFound(request, "no such route");
  if (!MethodAllowed(request, match->allow)) return MethodNotAllowed(request, match->allow);

  std::optional<std::string> who;
  if (!IsOpen(match->endpoint)) {
    who = Authenticate(request, context.auth);
    if (!who) {
      return Error(request, http::status::unauthorized, "UNAUTHENTICATED",
                   "log in (POST /api/v1/login) or send 'Authorization: Bearer <token>'");
    }
  }
  const bool is_post = request.method() == http::verb::post;
  Result<json> body = json::object();
  if (is_post) {
    body = ParseJsonBody(request);
    if (!body.ok()) return Error(request, context, body.status());
  }
  std::optional<int64_t> id;
  if (!match->id.empty()) {
    const int64_t min = match->endpoint == Endpoint::kRobotStop ? 0 : 1;
    const int64_t max = match->endpoint == Endpoint::kRobotStop
                            ? std::numeric_limits<int>::max()
                            : std::numeric_limits<int64_t>::max();
    id = ParseId(match->id, min, max);
    if (!id) return BadId(request, match->id, min);
  }

  Backend& backend = context.backend;
  switch (match->endpoint) {
    case Endpoint::kLogin: {
      for (const auto& [key, value] : body->items()) {
        if (key != "token") {
          return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                       "field '" + Excerpt(key) + "': unknown (expected token)");
        }
      }
      const auto it = body->find("token");
      if (it == body->end()) {
        return Error(request, http::status::bad_request, "INVALID_ARGUMENT",
                     "field 'token': required");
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
    case Endpoint::kLogout: {
      const auto cookie = request[http::field::cookie];
      if (auto id_value =
              FindCookie(std::string_view(cookie.data(), cookie.size()), kSessionCookieName)) {
        context.auth.Logout(*id_value);
      }
      HttpResponse response = JsonResponse(request, http::status::ok, {{"ok", true}});
      response.set(http::field::set_cookie, ExpiredSessionCookie());
      return response;
    }
    case Endpoint::kSession:
      return JsonResponse(request, http::status::ok,
                          {{"authenticated", Authenticate(request, context.auth).has_value()}});
    case Endpoint::kHealth:
      return JsonResponse(request, http::status::ok,
                          {{"ok", true}, {"version", context.options.version}});
    case Endpoint::kFleet:
      return JsonResponse(request, http::status::ok, FleetJson(backend.Fleet()));
    case Endpoint::kMissions: {
      if (!is_post) {
        const Result<std::vector<MissionInfo>> missions = backend.Missions();
        if (!missions.ok()) return Error(request, context, missions.status());
        return JsonResponse(request, http::status::ok, MissionsJson(*missions));
      }
      const auto start = ParseStartMission(*body);
      if (!start.ok()) return Error(request, context, start.status());
      return FromResult(request, context, backend.StartMission(*start, *who),
                        http::status::created);
    }
    case Endpoint::kMission:
      return FromResult(request, context, backend.Mission(*id));
    case Endpoint::kAbort:
      return FromResult(request, context, backend.AbortMission(*id, *who));
    case Endpoint::kRobotStop: {
      const Status status = backend.StopRobot(static_cast<int>(*id), *who);
      if (!status.ok()) return Error(request, context, status);
      return JsonResponse(request, http::status::ok, {{"ok", true}});
    }
    case Endpoint::kDownload: {
      auto download = backend.GetDownload(*id, match->name);
      if (!download.ok()) return Error(request, context, download.status());
      HttpResponse response{http::status::ok, request.version()};
      response.set(http::field::content_type, download->content_type.empty()
                                                  ? "application/octet-stream"
                                                  : download->content_type);
      const std::string filename = download->filename.empty() ? "mission-" + std::to_string(*id) +
                                                                    "-" + std::string(match->name)
                                                              : SafeFilename(download->filename);
      response.set(http::field::content_disposition, "attachment; filename=\"" + filename + "\"");
      response.set(http::field::cache_control, "no-store");
      response.set("X-Content-Type-Options", "nosniff");
      response.keep_alive(request.keep_alive());
      response.body() = std::move(download->body);
      response.prepare_payload();
      return response;
    }
    case Endpoint::kTiles: {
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
      auto tiles = backend.Tiles(*id, until);
      if (!tiles.ok()) return Error(request, context, tiles.status());
      HttpResponse response{http::status::ok, request.version()};
      response.set(http::field::content_type, "application/octet-stream");
      response.set(http::field::cache_control, "no-store");
      response.keep_alive(request.keep_alive());
      response.body() = TileFrame(*id, *tiles);
      response.prepare_payload();
      return response;
    }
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

HttpError HttpErrorFor(StatusCode code) {
  switch (code) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kOutOfRange:
      return {http::status::bad_request, "INVALID_ARGUMENT"};
    case StatusCode::kNotFound:
      return {http::status::not_found, "NOT_FOUND"};
    case StatusCode::kFailedPrecondition:
      return {http::status::conflict, "FAILED_PRECONDITION"};
    case StatusCode::kUnavailable:
    case StatusCode::kDeadlineExceeded:
    case StatusCode::kCancelled:
      return {http::status::service_unavailable, "UNAVAILABLE"};
    case StatusCode::kOk:  // An OK status is not an error: a bug of the caller.
    case StatusCode::kDataLoss:
    case StatusCode::kInternal:
      break;
  }
  return {http::status::internal_server_error, "INTERNAL"};
}

HttpResponse MakeErrorResponse(unsigned version, bool keep_alive, http::status status,
                               std::string_view code, std::string_view message) {
  HttpResponse response{status, version};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(keep_alive);
  response.body() = DumpJson({{"error", {{"code", code}, {"message", message}}}});
  response.prepare_payload();
  return response;
}

HttpResponse MakeErrorResponse(unsigned version, bool keep_alive, const Status& status) {
  const HttpError error = HttpErrorFor(status.code());
  return MakeErrorResponse(version, keep_alive, error.status, error.code, status.message());
}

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

std::optional<std::string> PercentDecode(std::string_view in, bool plus_is_space) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (c == '%') {
      if (i + 2 >= in.size()) return std::nullopt;  // Truncated escape.
      const int hi = hex(in[i + 1]);
      const int lo = hex(in[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::optional<std::map<std::string, std::string>> ParseQuery(std::string_view query) {
  std::map<std::string, std::string> out;
  size_t start = 0;
  while (start <= query.size()) {
    size_t end = query.find('&', start);
    if (end == std::string_view::npos) end = query.size();
    const std::string_view pair = query.substr(start, end - start);
    if (!pair.empty()) {
      const size_t eq = pair.find('=');
      auto key = PercentDecode(pair.substr(0, eq), true);
      auto value = PercentDecode(
          eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1), true);
      if (!key || !value) return std::nullopt;
      out[*key] = *value;
    }
    start = end + 1;
  }
  return out;
}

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

std::string DumpJson(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace cartomatic::gcs
