// Internal to request_handler.cpp: the fleet, missions and the commands to
// them (docs/api.md "Missions", "Robots"). Every route here is authenticated:
// `who` names the caller for the station's audit trail.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_MISSION_ROUTES_H_
#define CARTOMATIC_GCS_SERVER_HTTP_MISSION_ROUTES_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "gcs_server/http/request_handler.h"

namespace cartomatic::gcs::http_internal {

// GET /api/v1/fleet.
HttpResponse HandleFleet(const HttpRequest& request, RequestContext& context);

// GET /api/v1/missions (the list) or POST (start one, 201; `body` is the request's JSON).
HttpResponse HandleMissions(const HttpRequest& request, RequestContext& context, bool is_post,
                            const nlohmann::json& body, const std::string& who);

// GET /api/v1/missions/{id}.
HttpResponse HandleMission(const HttpRequest& request, RequestContext& context, int64_t id);

// POST /api/v1/missions/{id}/abort.
HttpResponse HandleAbort(const HttpRequest& request, RequestContext& context, int64_t id,
                         const std::string& who);

// POST /api/v1/robots/{id}/stop.
HttpResponse HandleRobotStop(const HttpRequest& request, RequestContext& context, int64_t id,
                             const std::string& who);

// Issue 17 §6 (docs/api.md "Placement"): GET /api/v1/placement (the last
// placement and the floor plan) or POST (a new one, 202).
HttpResponse HandlePlacement(const HttpRequest& request, RequestContext& context, bool is_post,
                             const nlohmann::json& body, const std::string& who);
// POST /api/v1/placement/{id}/outcome: the launcher's answer.
HttpResponse HandlePlacementOutcome(const HttpRequest& request, RequestContext& context, int64_t id,
                                    const nlohmann::json& body, const std::string& who);
// GET /api/v1/floor_plan.png: the floor plan as the start dialog draws it.
HttpResponse HandleFloorPlan(const HttpRequest& request, RequestContext& context);

}  // namespace cartomatic::gcs::http_internal

#endif  // CARTOMATIC_GCS_SERVER_HTTP_MISSION_ROUTES_H_
