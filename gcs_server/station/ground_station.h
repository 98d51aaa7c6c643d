// The ground station's domain (design brief: "mission control; aggregates
// keyframes and maps"): the fleet registry with its alerts, the live mission
// with its global map built from every robot's keyframes (paper §V), coverage,
// mission end, and the mission store behind its interface.
//
// Inputs come from the DDS thread as core values (gcs_bridge converts the
// samples), queries and commands from the HTTP threads, Tick() from the
// station's timer. Every answer is a typed value (station_types.h); the HTTP
// layer turns them into JSON and HTTP statuses, mission_exports into files.
// Commands leave through an injected CommandSink, live messages through a
// LiveOutput, time comes from one injected Clock, so tests run it without DDS,
// sockets or a real clock.
//
// Threading: safe for concurrent use. One mutex guards the state; under it
// run only in-memory work and the store's queued appends (which do not
// block). The live map is part of that state, so its own work (a keyframe's
// insertion, changed tiles, areas, frontiers, the live map's encoding for a
// download) runs under it. What a request could wait on runs outside it: the
// store's synchronous calls (create, update, flush) and every read
// (MissionArchive), the rebuild of a resumed mission's map from its
// keyframes, the mosaic of a past mission.
#ifndef CARTOMATIC_GCS_SERVER_STATION_GROUND_STATION_H_
#define CARTOMATIC_GCS_SERVER_STATION_GROUND_STATION_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "gcs_server/fleet/fleet_registry.h"
#include "gcs_server/fleet/mission_tracker.h"
#include "gcs_server/station/keyframe_ledger.h"
#include "gcs_server/station/mission_adoption.h"
#include "gcs_server/station/mission_archive.h"
#include "gcs_server/station/mission_store.h"
#include "gcs_server/station/station_clock.h"
#include "gcs_server/station/station_graph.h"
#include "gcs_server/station/station_map3d.h"
#include "gcs_server/station/station_objects.h"
#include "gcs_server/station/station_topology.h"
#include "gcs_server/station/station_types.h"
#include "gcs_server/station/station_walls.h"
#include "shared/core/fleet.h"
#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"
#include "shared/core/objects.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

// Where mission commands go (the bridge publishes them as DDS MissionCommand).
// Called with the station's lock released.
using CommandSink = std::function<Status(const MissionCommand&)>;
// Where keyframe requests go (the bridge publishes them as DDS KeyframeRequest).
// Called with the station's lock released.
using RequestSink = std::function<Status(const KeyframeRequest&)>;

// Where live messages go (the HTTP layer's hub, through its views). Called with
// the station's lock released, in the order things happened; implementations
// must be thread-safe and must not block.
class LiveOutput {
 public:
  virtual ~LiveOutput() = default;
  virtual void PublishFleet(const FleetState& fleet) = 0;
  virtual void Publish(const LiveMessage& message) = 0;
  // A batch of changed tiles of the mission's global map (kMaxTilesPerBatch at most).
  virtual void PublishTiles(int64_t mission, const TileBatch& tiles) = 0;
};

struct GroundStationOptions {
  mapping::GlobalMapOptions map;
  FleetRegistryOptions fleet;
  Duration coverage_period = std::chrono::seconds(2);  // Mission time between coverage samples.
  Duration pose_period = std::chrono::seconds(1);  // Mission time between stored poses per robot.
  Duration frontier_period = std::chrono::seconds(1);  // Station clock between frontier messages.
  size_t idle_keyframes = 8;        // Per robot, kept while no mission runs (inserted at start).
  KeyframeLedgerOptions keyframes;  // Asking the robots for what the station lacks.
  Duration default_time_limit = std::chrono::minutes(30);  // The contest's 30 minutes.
  // Reachable area of the reference floor plan (m²), evaluation only: coverage
  // fractions are explored / reference when > 0, else none.
  double reference_area_m2 = 0.0;
  // The mission's pose graph over every robot's keyframes (station_graph.h):
  // the live map, downloads and trajectories from the optimised poses. Its
  // map options are `map`'s. Off: each keyframe at the robot's own pose.
  bool optimize_map = true;
  StationGraphOptions graph;
  // A mission started before this station ran (over DDS by the runner, or by
  // another station) is adopted from the fleet's MissionCommand history
  // (mission_adoption.h, docs/operations.md "A station that starts late").
  MissionAdoptionOptions adoption;
  // How long a download of a mission that just ended waits for its final
  // optimisation (wall time; once per mission; keep it below the 10 s of
  // shared/gcs_client's requests). Zero: no wait, the download serves the map
  // as it is (live-optimised; the final optimisation's tiles follow within
  // seconds). Zero by default: a client that wants the final map waits for
  // the mission's `final_map` (MissionInfo::final_map, docs/api.md) before it
  // downloads, as `cartomatic mission` does.
  Duration final_map_timeout = std::chrono::seconds(0);
  // The mission's coloured 3D map from the robots' RGB-D keyframes (issue 14
  // §4, station_map3d.h).
  StationMap3dOptions map3d;
  // The mission's topological map (issue 15 §3–4, station_topology.h).
  StationTopologyOptions topology;
  // Issue 18 §2: a resumed mission's robots that never report to this
  // station are marked lost this long (station clock) after Resume(), and
  // the mission then ends by its rules (all final or lost: all_finished).
  Duration resume_absent_after = std::chrono::seconds(30);
  // The mission's objects from the robots' detections (issue 16 §3,
  // station_objects.h).
  StationObjectsOptions objects;
  // Issue 15 §2–4: the walls (station_walls.h).
  StationWallsOptions walls;
  // Issue 17 §6 (station_placement.h): the floor plan placements are checked
  // on and the start dialog shows (null = none: only the launcher checks),
  // and how long the launcher has to answer one.
  std::shared_ptr<const Grid2D<uint8_t>> floor_plan;
  StartPlacementsOptions placement;
};

class GroundStation {
 public:
  // `store` is owned. `clock` (the station clock: Unix-epoch wall time for
  // liveliness, event and mission times) is borrowed and must outlive this.
  GroundStation(std::unique_ptr<MissionStore> store, CommandSink commands, const Clock* clock,
                const GroundStationOptions& options = {});
  ~GroundStation();
  GroundStation(const GroundStation&) = delete;
  GroundStation& operator=(const GroundStation&) = delete;

  // After a restart: the newest mission the store says is running is resumed
  // (its map rebuilt from the stored keyframes, outside the lock, then swapped
  // in); older running ones are closed as kServerRestart. Call once, before
  // the inputs start.
  Status Resume();
  // Borrowed; may be null (no browsers). Set before the inputs start.
  void SetLiveSink(LiveOutput* sink);
  // Where the requests for missing keyframes go; none without it. Set before
  // the inputs start.
  void SetRequestSink(RequestSink sink);

  // --- inputs (DDS thread) ---
  void OnRobotState(const RobotStatus& state);
  void OnRobotLost(int robot, const std::string& reason);
  void OnKeyframe(int robot, const Keyframe& keyframe);
  // A robot's own tile, stored under its layer at the station's mission time.
  void OnRobotTile(int robot, const MapTile& tile);
  void OnGroundTruth(int robot, const Pose2& pose);  // Evaluation only.
  // A MissionCommand on the bus (the station's own, the runner's, another
  // station's; the durable history first when the station joins): the start of
  // a mission this station does not know is adopted at a later Tick (its
  // record created with the fleet's id, the robots asked for every keyframe);
  // an abort of the live mission that this station did not send ends it.
  void OnMissionCommand(const MissionCommand& command);
  // An RGB-D keyframe (issue 14 §4): into the 3D map of the mission that
  // takes the robot's keyframes (station_map3d_glue.cpp); none outside one.
  void OnRgbdKeyframe(int robot, const RgbdKeyframe& keyframe);
  // An object detection (issue 16 §4): fused into the objects of the mission
  // that takes the robot's keyframes (station_objects_glue.cpp); none outside one.
  void OnObjectDetection(int robot, const ObjectDetection& detection);
  // Drops counted by the bridge, shown in the fleet state.
  void SetDroppedSamples(uint64_t dropped);

  // Timer (~10 Hz): alerts for silent robots, mission end, tiles, fleet state.
  void Tick();
  // Fast timer (~50 Hz): the fleet state, only when a RobotState arrived since
  // the last one went out — a sample waits at most one fast period, not a Tick.
  void PublishFleetIfChanged();

  // --- the operator's queries and commands (HTTP threads) ---
  // Errors: kNotFound (no such mission or robot), kFailedPrecondition (a
  // mission is running, or none is), kUnavailable (too few live robots), and
  // the store's own.
  FleetState Fleet() const;
  Result<std::vector<MissionInfo>> Missions() const;  // Newest first.
  Result<MissionInfo> Mission(int64_t id) const;
  Result<MissionInfo> StartMission(const StartMissionRequest& request, const std::string& who);
  Result<MissionInfo> AbortMission(int64_t id, const std::string& who);
  Status StopRobot(int robot, const std::string& who);
  // Issue 17 §6 (ground_station_placement.cpp): the operator's start area,
  // checked (kInvalidArgument) and sent to the fleet as a MissionCommand
  // kPlace; kFailedPrecondition while a mission runs or another placement is
  // under way. The launcher's answer (kNotFound, kFailedPrecondition: not
  // the placement under way). The floor plan (null without one).
  Result<PlacementInfo> PlaceStart(const PlacementRequest& request, const std::string& who);
  Result<PlacementInfo> AnswerPlacement(uint32_t id, bool placed, std::string message,
                                        std::vector<Pose2> starts, const std::string& who);
  std::optional<PlacementInfo> Placement() const;
  const std::shared_ptr<const Grid2D<uint8_t>>& FloorPlan() const { return options_.floor_plan; }
  // The mission's global map as tiles, each at its latest version with t <=
  // `until` (mission clock), or the latest of all without it.
  Result<std::vector<mapping::VersionedTile>> Tiles(int64_t mission,
                                                    std::optional<Time> until) const;
  // For a live client: mission nullopt = the live or the last mission.
  Result<SubscriptionState> SubscriptionFor(std::optional<int64_t> mission,
                                            uint64_t tiles_since) const;

  // --- what a mission's downloads are made of (gcs_server/app/mission_exports.h) ---
  // 0..100 occupancy percent, kUnknownCell where unknown: the live map now, or
  // the mosaic of a past mission's stored tiles. kNotFound without a map yet.
  Result<Grid2D<uint8_t>> MissionMap(int64_t mission) const;
  Result<std::vector<PoseRow>> Poses(int64_t mission) const;  // The 1 Hz samples per robot.
  Result<std::vector<CoverageRow>> CoverageSamples(int64_t mission) const;
  Result<std::vector<EventRow>> Events(int64_t mission) const;
  Time Now() const { return clock_->Now(); }  // The station clock.
  // The mission's coloured 3D map (issue 14 §4) at the best poses the
  // station has, built outside the station's lock. kNotFound for a mission
  // without RGB-D keyframes (kept for the last few missions of this run).
  Result<std::vector<mapping::ColorVoxelPoint>> Map3dPoints(
      int64_t mission,
      mapping::ColorMap3d::PointKind kind = mapping::ColorMap3d::PointKind::kMean) const;
  std::optional<StationMap3dStats> Map3dStats(int64_t mission) const;
  // The mission's rooms, corridors, doors and graph (issue 15 §3–4) from its
  // map now (at most options.topology.min_interval old), computed outside
  // the station's lock (station_topology_glue.cpp). kNotFound without a map.
  Result<std::shared_ptr<const TopologySnapshot>> MissionTopology(int64_t mission) const;
  // The topology last computed for `mission` (by the timer or a request),
  // without computing; nullptr when none (walls4).
  std::shared_ptr<const TopologySnapshot> CachedTopology(int64_t mission) const;

  // station_guard.cpp (issue 18): a security event of the HTTP layer (a
  // wrong token, a throttled client) as an alert ("security: ...") of the live
  // mission (mission 0 without one); the message holds no secret.
  void RecordSecurityEvent(const std::string& message);
  // Keyframes the live mission's map refused (out of its area, over the cell
  // cap, malformed): counted, also in MissionInfo::refused_keyframes.
  // Issue 19 §2 (mission.mcap's scans): the mission's stored keyframes, read
  // from the store outside the lock (station_recording_glue.cpp).
  Result<std::vector<KeyframeRow>> StoredKeyframes(int64_t mission) const;
  // The mission's fused objects (issue 16 §3-4) at the best poses the station
  // has, fused outside the station's lock (station_objects_glue.cpp).
  // kNotFound for a mission without detections (kept for the last few
  // missions of this run).
  Result<ObjectsSnapshot> Objects(int64_t mission) const;
  // The version Objects(mission) would report now (0 without detections):
  // a cheap check for a client polling for changes.
  uint64_t ObjectsVersion(int64_t mission) const;
  // Issue 15 §2–4 (station_walls_glue.cpp): the mission's walls from its map
  // and stored keyframes at the station graph's poses, outside the station's
  // lock; a live mission's at most every walls.min_interval, an ended one's
  // on its final map.
  Result<std::shared_ptr<const MissionWalls>> Walls(int64_t mission) const;
  std::optional<StationWallsStats> WallsStats() const;

  // For tests and the final report.
  std::optional<int64_t> live_mission() const;
  Time mission_now() const;  // The newest mission-clock stamp seen.
  StoreStats store_stats() const { return store_->stats(); }
  // Waits until the store has committed everything (tests, shutdown).
  Status FlushStore() { return store_->Flush(); }

 private:
  struct Live {
    MissionInfo info;
    MissionPlan plan;
    mapping::GlobalMap map;
    Time next_coverage{};
    std::map<int, Time> next_pose;  // Per robot.
    KeyframeLedger ledger;          // What is stored, what to ask for.
    // Its pose graph (none with optimize_map off). Shared so that a download
    // can wait for the final optimisation with the lock released; destroyed
    // (the worker joined) only with the lock released.
    std::shared_ptr<StationGraph> graph;
    int refused_keyframes = 0;  // Stored, but refused by the map.
  };
  // Built under the lock, carried out after it is released, in this order.
  // Outboxes go out in the order they were posted (under the lock), whole and
  // one at a time: a mission's "finished" is never overtaken by a "running"
  // built before it on another thread.
  struct Outbox {
    std::optional<MissionRow> mission_update;  // Committed, then the store flushed.
    std::vector<MissionCommand> commands;
    std::vector<KeyframeRequest> requests;
    struct Tiles {
      int64_t mission = 0;
      TileBatch batch;
    };
    std::vector<Tiles> tiles;  // The live mission's, or a finished one's late ones.
    std::vector<LiveMessage> messages;
    std::optional<FleetState> fleet;
  };

  // Queues *out (emptied) for delivery in posting order. REQUIRES mu_ held.
  void Post(Outbox* out);
  // Delivers every posted outbox, this thread's included, before it returns;
  // one thread at a time. Called from inside a delivery (a sink calling the
  // station back), it returns at once: the delivery under way sends the new
  // outbox after its current one. REQUIRES mu_ not held.
  void Deliver();
  // One outbox: the store, the DDS commands and requests, the live sink.
  // REQUIRES send_mu_ held, mu_ not held.
  void DeliverOne(Outbox outbox);
  // ground_station_adoption.cpp: a settled start from the bus becomes the live
  // mission (the store's row created outside the lock, like StartMission).
  void AdoptDue();
  // Every other member function below: REQUIRES mu_ held.
  void RecordEvent(EventRow row, Outbox* out);
  void RecordFleetEvents(const std::vector<FleetEvent>& events, Outbox* out);
  // station_guard.cpp: the resumed mission's robots not heard since Resume()
  // marked lost once resume_absent_after has passed; the refused keyframe's
  // alert (the first few, then one per hundred).
  void MarkAbsentRobots(Time wall, Outbox* out);
  // harden5: one alert per robot whose stamps ran ahead of the mission clock.
  void ReportClockRefusals(Outbox* out);
  void RecordRefusedKeyframe(Live* mission, int robot, const Keyframe& keyframe, const Status& why,
                             Outbox* out);
  // station_guard.cpp (issue 18 §7): the store's health each tick; an alert
  // when it cannot write (a full disk), an event when it writes again, and the
  // mission update that could not be committed meanwhile tried again.
  void WatchStore(Time wall, Outbox* out);
  void EndMission(MissionEnd end, Outbox* out);
  // `mission` (its row created) becomes the live mission, with what the robots
  // sent while none ran; returns the mission that ended before it, to be
  // destroyed with the lock released.
  std::unique_ptr<Live> OpenLive(const MissionInfo& mission, Outbox* out);
  bool KnowsMission(int64_t id) const;  // Live, finishing or ended last.
  void FlushTiles(Outbox* out);
  // The keyframe into `mission`'s map and the store, once per (robot, seq).
  void TakeKeyframe(Live* mission, int robot, const Keyframe& keyframe, Outbox* out);
  // The mission that takes `robot`'s keyframes now: the live one, else the
  // one that ended last if the robot took part (late uploads), else none.
  Live* KeyframeMission(int robot);
  // The ended mission's late keyframes: tiles to the store and *out, counts updated.
  void FlushFinishing(Outbox* out);
  // The mission ended and the map its downloads serve (the stored tiles)
  // holds every keyframe it stored: every robot's recorded ones stored, none
  // refused, and with a graph its final optimisation applied with all of them.
  bool FinalMapComplete(const Live& mission) const;
  // station_graph_glue.cpp: the graph of a new mission; the worker's
  // rebuilt map swapped into the mission's (called on the worker, lock
  // released); a download that waits for the final optimisation; the stored
  // pose samples moved by the graph's corrections.
  std::shared_ptr<StationGraph> MakeGraph(int64_t mission);
  void OnGraphMap(int64_t mission, mapping::GlobalMap rebuilt, const MapOptimization& o);
  void AwaitFinalMap(int64_t mission) const;
  std::vector<PoseRow> Optimized(int64_t mission, std::vector<PoseRow> rows) const;
  void UpdateCoverage(Live* live) const;
  MissionInfo WithElapsed(MissionInfo mission) const;
  std::optional<MissionInfo> KnownMission(int64_t id) const;  // Live or just ended.
  FleetState FleetLocked(Time wall) const;

  GroundStationOptions options_;
  std::unique_ptr<MissionStore> store_;
  MissionArchive archive_;  // Over store_: every read, outside mu_.
  CommandSink commands_;
  const Clock* clock_;

  // Held while outboxes are delivered; taken only without mu_ held.
  std::mutex send_mu_;
  mutable std::mutex mu_;
  std::deque<Outbox> posted_;  // Not delivered yet, oldest first. Guarded by mu_.
  LiveOutput* live_ = nullptr;
  FleetRegistry fleet_;
  std::unique_ptr<Live> live_mission_;
  // The mission ended last, its map and ledger kept so that keyframes the
  // robots upload after the end still reach its store and final map (until
  // the next mission starts).
  std::unique_ptr<Live> finishing_;
  // A download gave up waiting for this mission's final map: the next do not wait.
  mutable int64_t final_wait_expired_ = 0;
  RequestSink requests_;
  // The mission ended last, as it is being committed: a request that comes
  // before the store has it still sees its final state.
  std::optional<MissionInfo> last_ended_;
  bool starting_ = false;       // StartMission is creating the mission row (outside the lock).
  MissionAdoption adoption_;    // Starts seen on the bus, for a mission to adopt.
  StartPlacements placements_;  // Issue 17 §6.
  // Tick's hook (ground_station_placement.cpp): a placement nobody answered.
  void ExpirePlacementLocked(Outbox* out);
  std::map<int, std::deque<Keyframe>> idle_keyframes_;
  std::map<int, Pose2> truth_;
  Time mission_now_{};
  MissionClock mission_clock_;  // harden5: what moves mission_now_ (station_clock.h).
  bool fleet_changed_ = false;  // A RobotState arrived since the last fleet state went out.
  uint64_t dropped_samples_ = 0;
  Time next_frontiers_{};
  std::optional<Time> resumed_at_;  // Station clock of Resume(), until MarkAbsentRobots ran.
  // Issue 14 §4: the 3D maps of the last kKeptMap3d missions, by mission id.
  static constexpr size_t kKeptMap3d = 4;
  // Mutable: a download of a mission whose map is not in memory (a station
  // restarted since) loads it from the store (station_map3d_glue.cpp).
  mutable std::map<int64_t, std::shared_ptr<StationMap3d>> map3d_;
  uint64_t rgbd_outside_missions_ = 0;  // RGB-D keyframes no mission took.
  // Issue 15 §3–4: the topological maps of the last kKeptTopology missions.
  static constexpr size_t kKeptTopology = 4;
  mutable std::map<int64_t, std::shared_ptr<StationTopology>> topology_;
  // Tick's hook (station_topology_glue.cpp): the live mission's topology
  // brought up to date on the timer, outside the lock (walls4).
  void RefreshTopologyOnTimer(int64_t mission);
  // The mission's 3D map rebuilt from its stored RGB-D keyframes, outside the
  // lock; kNotFound when the store has none.
  Result<std::shared_ptr<StationMap3d>> LoadStoredMap3d(int64_t mission) const;
  // Keeps `map` as the mission's (unless one is there: that one is returned),
  // evicting the oldest beyond kKeptMap3d. REQUIRES mu_ held.
  std::shared_ptr<StationMap3d> KeepMap3dLocked(int64_t mission,
                                                std::shared_ptr<StationMap3d> map) const;
  // Issue 14 §4: the best poses of a mission loaded from the store (its
  // stored LIDAR keyframes' graph replayed, pose_corrections.h), kept beside
  // its map3d_ entry. Guarded by mu_.
  mutable std::map<int64_t, std::shared_ptr<const PoseCorrections>> stored_poses_;
  // The RGB-D keyframes of `mission`'s 3D map in memory; none if not loaded.
  // REQUIRES mu_ held.
  std::optional<size_t> Map3dKeyframesLocked(int64_t mission) const;
  // The replayed graph's corrections of `mission`, outside the lock; none
  // (null) with optimize_map off or no stored keyframe.
  Result<std::shared_ptr<const PoseCorrections>> ReplayStoredPoses(int64_t mission) const;
  // Issue 16 §3-4 (station_objects_glue.cpp): the objects of the last
  // kKeptObjects missions, by mission id.
  static constexpr size_t kKeptObjects = 4;
  std::map<int64_t, std::shared_ptr<StationObjects>> objects_;
  uint64_t objects_outside_missions_ = 0;  // Detections no mission took.
  // Issue 18 §7 (station_guard.cpp): the store's health as the last tick saw
  // it, and a mission update the full store refused, to be tried again.
  StoreHealth store_health_;
  std::optional<MissionRow> retry_update_;
  // Issue 15 §2–4: the walls of the last few missions (own mutex).
  std::unique_ptr<StationWalls> walls_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_GROUND_STATION_H_
