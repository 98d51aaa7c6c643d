#include "gcs_server/http/request_parsing.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "gcs_server/http/http_errors.h"

namespace cartomatic::gcs {
namespace http_internal {
namespace {

using json = nlohmann::json;

constexpr int kMaxRobots = 64;                      // station_types.h StartMissionRequest::robots.
constexpr double kMaxTimeLimitS = 7 * 24 * 3600.0;  // A week: anything longer is a typo.
constexpr size_t kMaxStrategyLength = 64;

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

}  // namespace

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

Result<json> ParseJsonBody(const HttpRequest& request) {
  const std::string& body = request.body();
  // Checked for an empty body too (issue 18): a cross-site form or a
  // no-preflight fetch cannot send application/json, so every POST needs it.
  const auto content_type = request[http::field::content_type];
  if (!IsJsonContentType(std::string_view(content_type.data(), content_type.size()))) {
    return InvalidArgumentError(
        "header 'Content-Type': must be application/json (also for an empty body), got '" +
        Excerpt(std::string_view(content_type.data(), content_type.size())) + "'");
  }
  if (body.empty()) return json::object();
  json value;
  try {
    value = json::parse(body);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for numbers beyond a double ({"robots": 1e999}).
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

namespace {

// A JSON number that is finite (nlohmann parses 1e999 as infinity, which the
// body parser already refuses; this also refuses non-numbers).
std::optional<double> FiniteNumber(const json& value) {
  if (!value.is_number()) return std::nullopt;
  const double v = value.get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

Result<PlacementRequest> ParsePlacement(const json& body) {
  PlacementRequest out;
  bool has_x = false;
  bool has_y = false;
  for (const auto& [key, value] : body.items()) {
    const std::string field = "field '" + Excerpt(key) + "': ";
    if (key == "x" || key == "y") {
      const std::optional<double> v = FiniteNumber(value);
      if (!v) return InvalidArgumentError(field + "must be a finite number (m)");
      (key == "x" ? out.point.x() : out.point.y()) = *v;
      (key == "x" ? has_x : has_y) = true;
    } else if (key == "theta") {
      if (value.is_null()) continue;  // Same as absent: the layout's own heading.
      const std::optional<double> v = FiniteNumber(value);
      if (!v) return InvalidArgumentError(field + "must be a finite number (rad) or null");
      out.heading = *v;
    } else {
      return InvalidArgumentError(field + "unknown (expected x, y, theta)");
    }
  }
  if (!has_x) return InvalidArgumentError("field 'x': missing");
  if (!has_y) return InvalidArgumentError("field 'y': missing");
  return out;
}

Result<PlacementOutcome> ParsePlacementOutcome(const json& body) {
  constexpr size_t kMaxStarts = 64;
  constexpr size_t kMaxMessage = 500;
  PlacementOutcome out;
  bool has_placed = false;
  for (const auto& [key, value] : body.items()) {
    const std::string field = "field '" + Excerpt(key) + "': ";
    if (key == "placed") {
      if (!value.is_boolean()) return InvalidArgumentError(field + "must be true or false");
      out.placed = value.get<bool>();
      has_placed = true;
    } else if (key == "message") {
      if (!value.is_string()) return InvalidArgumentError(field + "must be a string");
      out.message = value.get<std::string>().substr(0, kMaxMessage);
    } else if (key == "starts") {
      if (!value.is_array() || value.size() > kMaxStarts) {
        return InvalidArgumentError(field + "must be an array of at most 64 [x, y, theta]");
      }
      for (const json& p : value) {
        std::optional<double> v[3];
        if (p.is_array() && p.size() == 3) {
          for (int k = 0; k < 3; ++k) v[k] = FiniteNumber(p[k]);
        }
        if (!v[0] || !v[1] || !v[2]) {
          return InvalidArgumentError(field + "each start must be [x, y, theta], finite numbers");
        }
        out.starts.emplace_back(*v[0], *v[1], *v[2]);
      }
    } else {
      return InvalidArgumentError(field + "unknown (expected placed, message, starts)");
    }
  }
  if (!has_placed) return InvalidArgumentError("field 'placed': missing");
  return out;
}

Time MissionTimeOfSeconds(double seconds) {
  constexpr double kLimit = 1.0e12;  // ~31700 years.
  const double clamped = std::clamp(seconds, -kLimit, kLimit);
  return Time(std::chrono::round<Duration>(std::chrono::duration<double>(clamped)));
}

}  // namespace http_internal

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

}  // namespace cartomatic::gcs
