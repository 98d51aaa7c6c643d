// What the HTTP/WebSocket layer asks of the ground station (docs/api.md). The
// web layer is an async adapter (style §13): it parses and authenticates
// requests, calls a Backend, and turns its typed answers into JSON
// (json_views.h) and a Status into one HTTP status, each in one place.
// gcs_server/app implements it over the station and its exports
// (station_backend.h); tests use a fake (testing/fake_backend.h).
#ifndef CARTOMATIC_GCS_SERVER_HTTP_BACKEND_H_
#define CARTOMATIC_GCS_SERVER_HTTP_BACKEND_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gcs_server/station/station_types.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

// A file to download.
struct Download {
  std::string content_type;  // "image/x-portable-graymap", "application/zip", ...
  std::string filename;      // For Content-Disposition.
  std::string body;
};

// The first messages a subscribing WebSocket client receives, ready for the
// socket (docs/api.md "subscribe"): made from the Backend's
// SubscriptionState by Backend::Subscribe.
struct LiveSnapshot {
  // The mission the subscription resolved to (the one in "hello"); the session
  // then receives LiveHub::PublishTiles frames of this mission only. nullopt
  // (no mission yet) = tiles of any mission.
  std::optional<int64_t> mission;
  std::string hello;                     // The "hello" JSON text.
  std::vector<std::string> tile_frames;  // Binary tile frames with versions > tiles_since.
  std::optional<std::string> fleet;      // The latest "fleet" JSON text, if any.
};

// Thread-safety: implementations are safe for concurrent use (called from the
// I/O threads). `who` names the caller for the event log ("session 3", "bearer").
// Errors are the station's (ground_station.h); the HTTP layer maps their codes.
class Backend {
 public:
  virtual ~Backend() = default;

  virtual FleetState Fleet() const = 0;
  virtual Result<std::vector<MissionInfo>> Missions() const = 0;  // Newest first.
  virtual Result<MissionInfo> Mission(int64_t id) const = 0;
  virtual Result<MissionInfo> StartMission(const StartMissionRequest& request,
                                           const std::string& who) = 0;
  virtual Result<MissionInfo> AbortMission(int64_t id, const std::string& who) = 0;
  virtual Status StopRobot(int robot, const std::string& who) = 0;

  // name: "map.pgm", "map.yaml", "map.png", "trajectories.json", "coverage.json",
  // "events.json", "bundle.zip". NotFound for other names or missions.
  virtual Result<Download> GetDownload(int64_t mission, std::string_view name) const = 0;
  // The mission's global map at `until` (mission clock; the latest without it).
  virtual Result<std::vector<mapping::VersionedTile>> Tiles(int64_t mission,
                                                            std::optional<Time> until) const = 0;
  // For {"type":"subscribe"}: mission nullopt = the live or last mission.
  virtual Result<SubscriptionState> SubscriptionFor(std::optional<int64_t> mission,
                                                    uint64_t tiles_since) const = 0;

  // A security event of the HTTP layer (issue 18: a wrong token, a client
  // throttled), recorded as an alert of the live mission (or of none). The
  // message names the client address, never a secret. Default: dropped.
  virtual void RecordSecurityEvent(const std::string& message) { (void)message; }
  // Issue 16 §4: the dashboard's poll of the mission's objects (objects.json,
  // or {"version", "unchanged": true} while they are still at `since`).
  // kNotFound by default (a backend without objects).
  virtual Result<std::string> ObjectsPoll(int64_t mission, std::optional<uint64_t> since) const {
    (void)since;
    return NotFoundError("mission " + std::to_string(mission) + " has no objects");
  }

  // Issue 17 §6, the start dialog (docs/api.md "Placement"): the operator's
  // start area, the launcher's answer, the last placement and the floor plan
  // it is checked on. A backend without them refuses placements
  // (kFailedPrecondition) and has no floor plan (null; FloorPlanPng
  // kNotFound).
  virtual Result<PlacementInfo> PlaceStart(const PlacementRequest& request,
                                           const std::string& who) {
    (void)request;
    (void)who;
    return FailedPreconditionError("this station cannot move the robots' start area");
  }
  virtual Result<PlacementInfo> AnswerPlacement(uint32_t id, bool placed, std::string message,
                                                std::vector<Pose2> starts, const std::string& who) {
    (void)placed;
    (void)message;
    (void)starts;
    (void)who;
    return NotFoundError("no placement " + std::to_string(id));
  }
  virtual std::optional<PlacementInfo> Placement() const { return std::nullopt; }
  virtual std::shared_ptr<const Grid2D<uint8_t>> FloorPlan() const { return nullptr; }
  virtual Result<Download> FloorPlanPng() const {
    return NotFoundError("the station has no floor plan (gcs-server --floor-plan)");
  }

  // SubscriptionFor as the socket sends it: the "hello" and "fleet" texts and
  // one binary frame per tile batch (json_views.h).
  Result<LiveSnapshot> Subscribe(std::optional<int64_t> mission, uint64_t tiles_since) const;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_BACKEND_H_
