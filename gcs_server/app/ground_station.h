// The ground station's state and behaviour (design brief: "DDS <-> HTTP/WebSocket
// bridge; mission control; aggregates keyframes and maps into SQLite"): the
// fleet registry with its alerts, the live mission with its global map built
// from every robot's keyframes, the store, and what goes out live to browsers.
//
// Inputs come from the DDS thread as plain values (gcs_bridge converts the
// samples), requests from the HTTP threads (the Backend interface), and Tick()
// from the station's timer. Commands leave through an injected CommandSink, live
// messages through a LiveOutput, so tests run it without DDS or sockets.
//
// Threading: safe for concurrent use; one mutex guards all state. Map
// encoding for downloads runs on a copy, outside the lock.
#ifndef CARTOMATIC_GCS_SERVER_APP_GROUND_STATION_H_
#define CARTOMATIC_GCS_SERVER_APP_GROUND_STATION_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcs_server/fleet/fleet_registry.h"
#include "gcs_server/fleet/mission_tracker.h"
#include "gcs_server/http/backend.h"
#include "gcs_server/storage/mission_store.h"
#include "shared/core/sensor_data.h"
#include "shared/core/time.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

// A mission command for the robots (the app publishes it as a DDS MissionCommand).
struct OutgoingCommand {
  enum class Kind { kStart, kAbort, kStopRobot };
  Kind kind = Kind::kStart;
  uint32_t mission_id = 0;
  int robot = -1;  // -1 = every robot.
  double time_limit_s = 0.0;
  std::string strategy;
};
using CommandSink = std::function<Status(const OutgoingCommand&)>;

// Where live messages go (the HTTP layer's hub). Called with the station's lock
// released; implementations must be thread-safe and must not block.
class LiveOutput {
 public:
  virtual ~LiveOutput() = default;
  virtual void PublishFleet(std::string json_text) = 0;
  virtual void PublishText(std::string json_text) = 0;
  virtual void PublishTiles(int64_t mission, std::string binary_frame) = 0;
};

struct GroundStationOptions {
  mapping::GlobalMapOptions map;
  FleetRegistryOptions fleet;
  double coverage_period_s = 2.0;  // Mission seconds between coverage samples.
  double pose_period_s = 1.0;      // Mission seconds between stored pose samples per robot.
  double frontier_period_s = 1.0;  // Wall seconds between frontier messages.
  size_t idle_keyframes = 8;       // Per robot, kept while no mission runs (inserted at start).
  double default_time_limit_s = 1800.0;  // The contest's 30 minutes.
  // Reachable area of the reference floor plan (m²), evaluation only: coverage
  // fractions are explored / reference when > 0, else null.
  double reference_area_m2 = 0.0;
};

class GroundStation : public Backend {
 public:
  // `store` is owned; `commands` is called with the lock held released.
  // `clock` (wall, for liveliness and event times) is borrowed and must outlive this.
  GroundStation(std::unique_ptr<MissionStore> store, CommandSink commands, const Clock* clock,
                const GroundStationOptions& options = {});
  ~GroundStation() override;
  GroundStation(const GroundStation&) = delete;
  GroundStation& operator=(const GroundStation&) = delete;

  // After a restart: a mission the store says is running is resumed (its map
  // rebuilt from the stored keyframes). Call once, before the inputs start.
  Status Resume();
  // Borrowed; may be null (no browsers). Set before the inputs start.
  void SetLiveSink(LiveOutput* sink);

  // --- inputs (DDS thread) ---
  void OnRobotState(const RobotSnapshot& state);
  void OnRobotLost(int robot, const std::string& reason);
  void OnKeyframe(int robot, uint32_t seq, double t, const Pose2& pose, const LaserScan& scan);
  void OnRobotTile(int robot, const MapTile& tile, double t);
  void OnGroundTruth(int robot, double t, const Pose2& pose);
  // Drops counted by the bridge, shown in the fleet message.
  void SetDroppedSamples(uint64_t dropped);

  // Timer (~10 Hz): alerts for silent robots, mission end, tiles, fleet state.
  void Tick();
  // Fast timer (~50 Hz): the fleet state, only when a RobotState arrived since
  // the last one went out — a sample waits at most one fast period, not a Tick.
  void PublishFleetIfChanged();

  // --- Backend (HTTP threads) ---
  nlohmann::json Fleet() const override;
  nlohmann::json Missions() const override;
  Result<nlohmann::json> Mission(int64_t id) const override;
  Result<nlohmann::json> StartMission(const StartMissionRequest& request,
                                      const std::string& who) override;
  Result<nlohmann::json> AbortMission(int64_t id, const std::string& who) override;
  Status StopRobot(int robot, const std::string& who) override;
  Result<Download> GetDownload(int64_t mission, std::string_view name) const override;
  Result<std::string> Tiles(int64_t mission, std::optional<double> until) const override;
  Result<LiveSnapshot> Subscribe(std::optional<int64_t> mission,
                                 uint64_t tiles_since) const override;

  // For tests and the final report.
  std::optional<int64_t> live_mission() const;
  double now_t() const;
  StoreStats store_stats() const { return store_->stats(); }
  // Waits until the store has committed everything (tests, shutdown).
  Status FlushStore() { return store_->Flush(); }

 private:
  struct Live {
    MissionRow row;
    MissionPlan plan;
    mapping::GlobalMap map;
    double next_coverage_t = 0.0;
    std::map<int, double> next_pose_t;  // Per robot.
    explicit Live(const mapping::GlobalMapOptions& o) : map(o) {}
  };
  struct Outbox {  // Built under the lock, sent after it is released.
    std::vector<std::string> texts;
    std::vector<std::string> tile_frames;
    int64_t tile_mission = 0;
    std::optional<std::string> fleet;
    std::vector<OutgoingCommand> commands;
  };

  void Send(Outbox outbox);
  void RecordEvent(EventRow row, Outbox* out);  // REQUIRES: mu_ held.
  void RecordFleetEvents(const std::vector<FleetEvent>& events, Outbox* out);  // mu_ held.
  void EndMission(const std::string& reason, Outbox* out);                     // mu_ held.
  void FlushTiles(Outbox* out);                                                // mu_ held.
  nlohmann::json MissionJson(const MissionRow& row) const;                     // mu_ held.
  nlohmann::json FleetJsonLocked() const;                                      // mu_ held.
  Result<MissionRow> FindMission(int64_t id) const;                            // mu_ held.
  Result<Grid2D<uint8_t>> MissionMap(int64_t id) const;                        // Takes mu_ itself.
  int64_t WallMs() const;

  GroundStationOptions options_;
  std::unique_ptr<MissionStore> store_;
  CommandSink commands_;
  const Clock* clock_;
  LiveOutput* live_ = nullptr;

  mutable std::mutex mu_;
  FleetRegistry fleet_;
  std::unique_ptr<Live> live_mission_;
  std::map<int, std::deque<std::pair<Pose2, LaserScan>>> idle_keyframes_;
  std::map<int, std::pair<double, Pose2>> truth_;
  double now_t_ = 0.0;
  bool fleet_changed_ = false;  // A RobotState arrived since the last fleet frame.
  uint64_t dropped_samples_ = 0;
  Time next_frontiers_{};
  std::string frontiers_text_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_GROUND_STATION_H_
