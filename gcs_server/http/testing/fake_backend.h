// An in-memory Backend (backend.h) for the HTTP layer's tests and benchmark:
// missions, robots, downloads and tiles held in maps, answering with the same
// typed values as the real station for the cases docs/api.md names (409 while
// running, 503 with too few robots, 404 unknown ids), so the HTTP layer's JSON
// views and status mapping are what the tests exercise. Safe for concurrent
// use (one mutex).
#ifndef CARTOMATIC_GCS_SERVER_HTTP_TESTING_FAKE_BACKEND_H_
#define CARTOMATIC_GCS_SERVER_HTTP_TESTING_FAKE_BACKEND_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcs_server/http/backend.h"
#include "gcs_server/http/request_handler.h"

namespace cartomatic::gcs::testing {

// Builds one HTTP/1.1 request (Host 127.0.0.1:8080, the given headers, the
// body with its Content-Length) and routes it through HandleRequest with
// `context`: the handler tests' one way to call the handler.
HttpResponse CallHandler(RequestContext context, http::verb method, const std::string& target,
                         const std::string& body = "",
                         const std::vector<std::pair<std::string, std::string>>& headers = {});

struct FakeTile {
  int32_t tx = 0;
  int32_t ty = 0;
  uint64_t version = 0;
  float resolution = 0.05f;
  float t = 0.0f;
  uint8_t fill = 255;  // Every cell of the tile.
};

// The binary tile frame of docs/api.md carrying `tiles`.
std::string MakeTileFrame(uint32_t mission, const std::vector<FakeTile>& tiles);

// Parsed header + tiles of a frame made by MakeTileFrame (for assertions).
struct ParsedTileFrame {
  uint32_t mission = 0;
  std::vector<FakeTile> tiles;
};
std::optional<ParsedTileFrame> ParseTileFrame(const std::string& frame);

class FakeBackend : public Backend {
 public:
  explicit FakeBackend(int live_robots = 3);

  // Test controls.
  void SetFleet(FleetState fleet);
  // The socket tests' form: a fleet message without "type", of which only the
  // mission time "t" is kept (they only need some fleet state to exist).
  void SetFleet(const nlohmann::json& fleet);
  int64_t AddMission(const std::string& state);  // A mission in this state; returns its id.
  void AddTile(int64_t mission, FakeTile tile);
  std::vector<std::string> calls() const;  // "StartMission robots=2 who=bearer", ...
  int subscriptions() const;               // SubscriptionFor calls (snapshots built).
  // Every query and command answers this error from now on (the error-path
  // audit of issue 18: what the store might say must not reach the client).
  void FailWith(Status status);

  // Backend: missions in a map, 409 while one runs, 503 beyond live_robots,
  // 404 for unknown ids; downloads are "fake <name> of mission <id>"; each
  // stored tile is its own batch (as a store streaming rows would send them).
  FleetState Fleet() const override;
  Result<std::vector<MissionInfo>> Missions() const override;
  Result<MissionInfo> Mission(int64_t id) const override;
  Result<MissionInfo> StartMission(const StartMissionRequest& request,
                                   const std::string& who) override;
  Result<MissionInfo> AbortMission(int64_t id, const std::string& who) override;
  Status StopRobot(int robot, const std::string& who) override;
  Result<Download> GetDownload(int64_t mission, std::string_view name) const override;
  Result<std::vector<mapping::VersionedTile>> Tiles(int64_t mission,
                                                    std::optional<Time> until) const override;
  Result<SubscriptionState> SubscriptionFor(std::optional<int64_t> mission,
                                            uint64_t tiles_since) const override;
  // Kept in calls() as "SecurityEvent <message>".
  void RecordSecurityEvent(const std::string& message) override;
  // Issue 17 §6: kept in calls() as "PlaceStart x=1.5 y=2 theta=none
  // who=bearer" and "AnswerPlacement 1 placed=1 starts=2 who=bearer"; one
  // placement at a time, ids from 1; 409 while a mission runs.
  Result<PlacementInfo> PlaceStart(const PlacementRequest& request,
                                   const std::string& who) override;
  Result<PlacementInfo> AnswerPlacement(uint32_t id, bool placed, std::string message,
                                        std::vector<Pose2> starts, const std::string& who) override;
  std::optional<PlacementInfo> Placement() const override;

 private:
  MissionInfo NewMission(int64_t id, MissionState state) const;
  bool AnyRunning() const;  // REQUIRES: mu_ held.

  const int live_robots_;
  mutable std::mutex mu_;
  std::optional<FleetState> fleet_;                 // Guarded by mu_.
  std::map<int64_t, MissionInfo> missions_;         // Guarded by mu_.
  std::map<int64_t, std::vector<FakeTile>> tiles_;  // Guarded by mu_.
  std::vector<std::string> calls_;                  // Guarded by mu_.
  std::optional<Status> failure_;                   // Guarded by mu_.
  mutable int subscriptions_ = 0;                   // Guarded by mu_.
  std::optional<PlacementInfo> placement_;          // Guarded by mu_.
};

}  // namespace cartomatic::gcs::testing

#endif  // CARTOMATIC_GCS_SERVER_HTTP_TESTING_FAKE_BACKEND_H_
