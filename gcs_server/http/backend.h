// What the HTTP/WebSocket layer asks of the ground station (docs/api.md). The
// web layer is an async adapter (style §13): it parses and authenticates
// requests, calls a Backend, and turns a Status into one HTTP status in one
// place. gcs_server/app implements it over the fleet model and the mission
// store; tests use a fake.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_BACKEND_H_
#define CARTOMATIC_GCS_SERVER_HTTP_BACKEND_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::gcs {

// POST /api/v1/missions, already validated for types and ranges by the HTTP layer.
struct StartMissionRequest {
  std::optional<int> robots;     // 1..64; nullopt = every live robot.
  double time_limit_s = 1800.0;  // > 0.
  std::string strategy;          // Empty = the nodes' default.
};

// A file to download.
struct Download {
  std::string content_type;  // "image/x-portable-graymap", "application/zip", ...
  std::string filename;      // For Content-Disposition.
  std::string body;
};

// The first messages a subscribing WebSocket client receives (docs/api.md).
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
class Backend {
 public:
  virtual ~Backend() = default;

  virtual nlohmann::json Fleet() const = 0;     // "fleet" message without "type".
  virtual nlohmann::json Missions() const = 0;  // {"missions": [...]}.
  virtual Result<nlohmann::json> Mission(int64_t id) const = 0;
  virtual Result<nlohmann::json> StartMission(const StartMissionRequest& request,
                                              const std::string& who) = 0;
  virtual Result<nlohmann::json> AbortMission(int64_t id, const std::string& who) = 0;
  virtual Status StopRobot(int robot, const std::string& who) = 0;

  // name: "map.pgm", "map.yaml", "map.png", "trajectories.json", "coverage.json",
  // "events.json", "bundle.zip". NotFound for other names or missions.
  virtual Result<Download> GetDownload(int64_t mission, std::string_view name) const = 0;
  // Binary tile frame of the mission's global map at `until` (latest without it).
  virtual Result<std::string> Tiles(int64_t mission, std::optional<double> until) const = 0;

  // For {"type":"subscribe"}: mission nullopt = the live or last mission.
  virtual Result<LiveSnapshot> Subscribe(std::optional<int64_t> mission,
                                         uint64_t tiles_since) const = 0;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_BACKEND_H_
