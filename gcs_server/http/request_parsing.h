// Internal to request_handler.cpp and its route files: splitting the target,
// path parameters, JSON bodies and their validation into typed requests.
// (PercentDecode and ParseQuery are public, in request_handler.h.)
#ifndef CARTOMATIC_GCS_SERVER_HTTP_REQUEST_PARSING_H_
#define CARTOMATIC_GCS_SERVER_HTTP_REQUEST_PARSING_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "gcs_server/http/backend.h"
#include "gcs_server/http/request_handler.h"
#include "shared/core/status.h"

namespace cartomatic::gcs::http_internal {

// Whether the request's method is one of `allow` ("GET, POST").
bool MethodAllowed(const HttpRequest& request, std::string_view allow);

// "a/b//c" -> {"a", "b", "", "c"}.
std::vector<std::string_view> SplitPath(std::string_view path);

// Decimal digits only (no sign, no spaces) in [min, max].
std::optional<int64_t> ParseId(std::string_view text, int64_t min, int64_t max);

// The 400 for a path parameter ParseId refused.
HttpResponse BadId(const HttpRequest& request, std::string_view text, int64_t min);

// The JSON object of a POST body: an empty body is {} (every field of the
// routes is optional or reported as missing by name). Content-Type must be
// application/json even for an empty body; malformed JSON, numbers out of
// range and non-objects are kInvalidArgument (400), never an exception.
Result<nlohmann::json> ParseJsonBody(const HttpRequest& request);

// The body of POST /api/v1/missions, field by field.
Result<StartMissionRequest> ParseStartMission(const nlohmann::json& body);
// Issue 17 §6: POST /api/v1/placement {"x", "y", "theta"?} (theta null =
// absent). kInvalidArgument naming the field: missing x or y, a value that
// is not a number, an unknown field. The floor plan is the station's check.
Result<PlacementRequest> ParsePlacement(const nlohmann::json& body);
// POST /api/v1/placement/{id}/outcome {"placed", "message"?, "starts"?}:
// starts [[x, y, theta], ...] (finite numbers), at most 64.
struct PlacementOutcome {
  bool placed = false;
  std::string message;
  std::vector<Pose2> starts;
};
Result<PlacementOutcome> ParsePlacementOutcome(const nlohmann::json& body);

// Mission seconds of a query parameter as mission-clock time; beyond any
// mission (a typo, 1e300) it saturates instead of overflowing the clock.
Time MissionTimeOfSeconds(double seconds);

}  // namespace cartomatic::gcs::http_internal

#endif  // CARTOMATIC_GCS_SERVER_HTTP_REQUEST_PARSING_H_
