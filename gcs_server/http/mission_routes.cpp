#include "gcs_server/http/mission_routes.h"

#include <vector>

#include "gcs_server/http/http_errors.h"
#include "gcs_server/http/json_views.h"
#include "gcs_server/http/request_parsing.h"

namespace cartomatic::gcs::http_internal {
namespace {

HttpResponse FromResult(const HttpRequest& request, const RequestContext& context,
                        const Result<MissionInfo>& result,
                        http::status ok_status = http::status::ok) {
  if (!result.ok()) return Error(request, context, result.status());
  return JsonResponse(request, ok_status, MissionJson(*result));
}

}  // namespace

HttpResponse HandleFleet(const HttpRequest& request, RequestContext& context) {
  return JsonResponse(request, http::status::ok, FleetJson(context.backend.Fleet()));
}

HttpResponse HandleMissions(const HttpRequest& request, RequestContext& context, bool is_post,
                            const nlohmann::json& body, const std::string& who) {
  Backend& backend = context.backend;
  if (!is_post) {
    const Result<std::vector<MissionInfo>> missions = backend.Missions();
    if (!missions.ok()) return Error(request, context, missions.status());
    return JsonResponse(request, http::status::ok, MissionsJson(*missions));
  }
  const auto start = ParseStartMission(body);
  if (!start.ok()) return Error(request, context, start.status());
  return FromResult(request, context, backend.StartMission(*start, who), http::status::created);
}

HttpResponse HandleMission(const HttpRequest& request, RequestContext& context, int64_t id) {
  return FromResult(request, context, context.backend.Mission(id));
}

HttpResponse HandleAbort(const HttpRequest& request, RequestContext& context, int64_t id,
                         const std::string& who) {
  return FromResult(request, context, context.backend.AbortMission(id, who));
}

HttpResponse HandleRobotStop(const HttpRequest& request, RequestContext& context, int64_t id,
                             const std::string& who) {
  const Status status = context.backend.StopRobot(static_cast<int>(id), who);
  if (!status.ok()) return Error(request, context, status);
  return JsonResponse(request, http::status::ok, {{"ok", true}});
}

HttpResponse HandlePlacement(const HttpRequest& request, RequestContext& context, bool is_post,
                             const nlohmann::json& body, const std::string& who) {
  Backend& backend = context.backend;
  if (!is_post) {
    return JsonResponse(request, http::status::ok,
                        PlacementStateJson(backend.Placement(), backend.FloorPlan().get()));
  }
  const Result<PlacementRequest> place = ParsePlacement(body);
  if (!place.ok()) return Error(request, context, place.status());
  const Result<PlacementInfo> placement = backend.PlaceStart(*place, who);
  if (!placement.ok()) return Error(request, context, placement.status());
  return JsonResponse(request, http::status::accepted, PlacementJson(*placement));
}

HttpResponse HandlePlacementOutcome(const HttpRequest& request, RequestContext& context, int64_t id,
                                    const nlohmann::json& body, const std::string& who) {
  Result<PlacementOutcome> outcome = ParsePlacementOutcome(body);
  if (!outcome.ok()) return Error(request, context, outcome.status());
  const Result<PlacementInfo> placement =
      context.backend.AnswerPlacement(static_cast<uint32_t>(id), outcome->placed,
                                      std::move(outcome->message), std::move(outcome->starts), who);
  if (!placement.ok()) return Error(request, context, placement.status());
  return JsonResponse(request, http::status::ok, PlacementJson(*placement));
}

HttpResponse HandleFloorPlan(const HttpRequest& request, RequestContext& context) {
  Result<Download> png = context.backend.FloorPlanPng();
  if (!png.ok()) return Error(request, context, png.status());
  HttpResponse response{http::status::ok, request.version()};
  response.set(http::field::content_type, png->content_type);
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  response.body() = std::move(png->body);
  response.prepare_payload();
  return response;
}

}  // namespace cartomatic::gcs::http_internal
