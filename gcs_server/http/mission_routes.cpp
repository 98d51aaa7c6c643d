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

}  // namespace cartomatic::gcs::http_internal
