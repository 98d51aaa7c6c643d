// The station's typed answers as the JSON of docs/api.md (and web/src/types.ts):
// the one place where field names, rounding and wire time units (seconds as
// `t`, Unix milliseconds as `wall_ms`) are decided. REST responses, live
// messages, the subscription snapshot and the downloads' JSON files all use
// these views.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_JSON_VIEWS_H_
#define CARTOMATIC_GCS_SERVER_HTTP_JSON_VIEWS_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcs_server/http/backend.h"
#include "gcs_server/station/mission_store.h"
#include "gcs_server/station/station_types.h"
#include "shared/core/time.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

// Rounds for the wire: millimetres and milliradians are plenty for a display.
double RoundTo(double value, double step);

// docs/api.md "Mission".
nlohmann::json MissionJson(const MissionInfo& mission);
// {"missions": [Mission...]}.
nlohmann::json MissionsJson(const std::vector<MissionInfo>& missions);
// docs/api.md "Event" (events.json; the live "event" message adds "mission").
nlohmann::json EventJson(const EventRow& event);
// GET /api/v1/fleet: the "fleet" message without "type".
nlohmann::json FleetJson(const FleetState& fleet);
// Issue 17 §6, docs/api.md "Placement".
nlohmann::json PlacementJson(const PlacementInfo& placement);
// GET /api/v1/placement: {"placement": Placement|null, "floor_plan": {...}|null}.
nlohmann::json PlacementStateJson(const std::optional<PlacementInfo>& placement,
                                  const Grid2D<uint8_t>* floor_plan);

// Text messages of the live stream, serialised.
std::string FleetMessage(const FleetState& fleet);
std::string HelloMessage(const SubscriptionState& state);
// "mission", "event", "coverage" or "frontiers".
std::string LiveMessageText(const LiveMessage& message);

// The binary tile frame (tile_frame.h) of one batch of a mission's tiles.
std::string TileFrame(int64_t mission, const std::vector<mapping::VersionedTile>& tiles);
// Hello, one frame per batch, fleet.
LiveSnapshot SnapshotOf(const SubscriptionState& state);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_JSON_VIEWS_H_
