// A typed client of the ground station's REST API (docs/api.md, "REST") for
// programs that drive the station without a browser: `cartomatic mission`
// starts and aborts missions through it and downloads the archive afterwards.
// Blocking, one request per connection (the HTTP client underneath), a
// deadline per call; authenticated with the station's bearer token.
#ifndef CARTOMATIC_SHARED_GCS_CLIENT_STATION_CLIENT_H_
#define CARTOMATIC_SHARED_GCS_CLIENT_STATION_CLIENT_H_

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::gcs_client {

struct StationAddress {
  std::string host = "127.0.0.1";
  uint16_t port = 0;
  std::string token;  // The operator token (<data-dir>/token); sent as a bearer token.
  std::chrono::milliseconds timeout{10000};  // Per request: connect, write and read.
  // For DownloadBundle: the archive is made on request (the 3D map rebuilt at
  // the final poses, two PLYs), which a loaded machine can take tens of
  // seconds for; a wait on wall time that a busy CPU must not fail.
  std::chrono::milliseconds bundle_timeout{120000};
};

// The token file a station writes at its first start, trimmed. kNotFound
// while it is not there yet.
Result<std::string> ReadStationToken(const std::string& data_dir);

// A mission as the station reports it (docs/api.md, "Mission").
struct StationMission {
  enum class State { kRunning, kFinished, kAborted };
  uint32_t id = 0;
  State state = State::kRunning;
  std::vector<int> robots;  // Taking part.
  Duration time_limit{};
  std::string strategy;            // Empty = the nodes' default.
  std::optional<Time> started;     // Mission clock.
  std::optional<Time> ended;       // Mission clock.
  std::optional<MissionEnd> end;   // Why it ended, when it did for one of the fleet's reasons.
  std::optional<double> coverage;  // 0..1, when the station has a reference floor plan.
  // Keyframes per robot, recorded vs stored (docs/api.md); empty when the
  // station does not know (a mission it read back from its store).
  struct Keyframes {
    int robot = 0;
    uint32_t recorded = 0;
    uint64_t stored = 0;
    uint64_t missing = 0;
  };
  std::vector<Keyframes> keyframes;
  bool keyframes_complete = false;
  int keyframes_in_map = 0;
  // Refused by the station's map (issue 18: outside the mission's area, over
  // its cell cap); 0 from a station without the field.
  int keyframes_refused = 0;
  // The mission ended and its final map (the downloads') holds every keyframe
  // recorded (docs/api.md "final_map"); false from a station without it.
  bool final_map = false;
  // Mission clock at which a station that started late adopted it; none = a
  // station started it (docs/api.md "adopted_t").
  std::optional<Time> adopted;
};

// What to start; unset fields take the station's defaults (every live robot,
// 1800 s, the nodes' strategy).
struct MissionStart {
  std::optional<int> robots;
  std::optional<Duration> time_limit;
  std::optional<std::string> strategy;
};

// Errors: the transport's (kUnavailable naming host:port, kDeadlineExceeded);
// an HTTP error status as 400 kInvalidArgument, 401/403/409 kFailedPrecondition,
// 404 kNotFound, 503 kUnavailable, others kInternal, with the method, path,
// status and the station's message; a reply that is not the documented JSON
// as kDataLoss naming the field.
// Thread-compatible: no state beyond the address; calls may run concurrently.
class StationClient {
 public:
  explicit StationClient(StationAddress address) : address_(std::move(address)) {}

  const StationAddress& address() const { return address_; }
  // "http://127.0.0.1:8080/".
  std::string Url() const;

  // GET /api/v1/health: Ok once the station answers.
  Status Health() const;
  // POST /api/v1/missions. kUnavailable: fewer live robots than asked (yet);
  // kFailedPrecondition: a mission is running.
  Result<StationMission> StartMission(const MissionStart& start) const;
  // POST /api/v1/missions/{id}/abort. kFailedPrecondition: it is not running.
  Result<StationMission> AbortMission(uint32_t id) const;
  Result<StationMission> GetMission(uint32_t id) const;
  // Newest first.
  Result<std::vector<StationMission>> Missions() const;
  // The running mission, if any: poll it to see an operator's start.
  Result<std::optional<StationMission>> RunningMission() const;
  // GET /api/v1/missions/{id}/bundle.zip: the archive's bytes.
  Result<std::string> DownloadBundle(uint32_t id) const;
  // GET /api/v1/missions/{id}/mission.mcap (issue 19 §2): the recording's bytes.
  Result<std::string> DownloadMcap(uint32_t id) const;
  // Issue 17 §6: POST /api/v1/placement/{id}/outcome, the launcher's answer
  // to the station's place command `id`: placed at `starts` (one per robot),
  // or not, with why. kFailedPrecondition: the station is not waiting for it.
  Status ReportPlacement(uint32_t id, bool placed, const std::string& message,
                         const std::vector<Pose2>& starts) const;

 private:
  struct Reply {
    int status = 0;
    std::string body;
  };
  // The exchange; a status other than `expected` is an error (see above).
  Result<Reply> Call(const std::string& method, const std::string& target, int expected,
                     const std::string& body = {},
                     std::optional<std::chrono::milliseconds> timeout = {}) const;
  Result<StationMission> MissionCall(const std::string& method, const std::string& target,
                                     int expected, const std::string& body = {}) const;

  StationAddress address_;
};

}  // namespace cartomatic::gcs_client

#endif  // CARTOMATIC_SHARED_GCS_CLIENT_STATION_CLIENT_H_
