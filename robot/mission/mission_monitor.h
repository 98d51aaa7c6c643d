// What a supervisor (`cartomatic mission`, later the ground station) learns
// about a running mission from the fleet's topics: the merged map, coverage of
// the floor plan over simulated time (paper §V, Fig. 6 "time to explore"), each
// robot's estimated and true trajectory and their error, distances and final
// states, and when the mission is over.
//
// Fed with converted samples (core types, no DDS): the app turns RobotState,
// MapTile, GroundTruthPose and SimClock into these calls. Every decision is
// taken on the stamps it is given (simulated time), never on a clock of its own,
// so the same samples give the same result.
#ifndef CARTOMATIC_ROBOT_MISSION_MISSION_MONITOR_H_
#define CARTOMATIC_ROBOT_MISSION_MISSION_MONITOR_H_

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/node/fleet_map.h"
#include "shared/core/fleet.h"
#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::mission {

// One RobotState sample.
struct RobotReport {
  int robot = 0;
  Time stamp{};
  Pose2 pose;  // Estimated, mission frame.
  RobotMode mode = RobotMode::kIdle;
  double distance = 0.0;  // Travelled since the start, from the pose estimates (m).
  std::string detail;     // Why the last transition happened.
  LocalisationState localisation = LocalisationState::kOk;  // The robot's own estimate.
  double localisation_quality = 1.0;                        // Its quality figure, 0..1.
  // Keyframes recorded since the node started; final once the mode is
  // (docs/node.md "Keeping the keyframes").
  uint32_t keyframes_recorded = 0;
  // Issue 14 §3: the Kinect's calibration and its residual (m).
  CalibrationState calibration = CalibrationState::kNone;
  double calibration_residual = 0.0;
};

struct StampedPose2 {
  Time stamp{};
  Pose2 pose;
};

struct MissionMonitorOptions {
  int robots = 1;                                      // Robot ids 0..robots-1.
  int tile_level = 1;                                  // MapTile level merged (others are ignored).
  Duration coverage_period = std::chrono::seconds(2);  // Coverage sampled this often (sim).
  Duration time_limit = Duration::zero();              // Mission length from Start(); 0 = none.
  // An estimate is paired with the truth interpolated between the two truth
  // samples around its stamp when they are at most this far apart.
  Duration max_truth_gap = std::chrono::milliseconds(250);
  // Issue 17 §3: a coverage sample at T counts the tiles stamped <= T and is
  // taken once the clock reaches T + tile_delay, so what it counts does not
  // depend on when the tiles arrived (tiles without a stamp count at once).
  Duration tile_delay = Duration::zero();  // cartomatic mission: 0.5 s.
  // A robot whose RobotState writer lost liveliness (a wall-clock lease) is
  // silent, not lost, until it stays so this long in simulated time: a loaded
  // machine that stalls a process (or this one) for longer than the lease is
  // not a fleet of lost robots. In lockstep the simulator waits for a late
  // node (up to its --lockstep-timeout), so a short stall uses little of it.
  Duration silent_grace = std::chrono::seconds(10);
};

struct CoverageSample {
  double time_s = 0.0;    // Simulated seconds since Start().
  double fraction = 0.0;  // Known part of the reachable area, 0..1.
  int64_t known_cells = 0;
};

// Position error of the estimated trajectory against the ground truth.
struct TrajectoryError {
  int pairs = 0;      // Estimates with a truth to compare with.
  double rmse = 0.0;  // m.
  double max = 0.0;   // m.
};

struct TrajectoryPair {
  Time stamp{};
  Pose2 estimated;
  Pose2 truth;  // Interpolated at stamp.
};

// What is known about one robot.
struct RobotRecord {
  int robot = 0;
  bool seen = false;  // At least one RobotReport arrived.
  bool lost = false;  // Its process is gone, or its DDS writer for silent_grace.
  std::string lost_reason;
  // Lost only for its silence (not a process exit): a report takes it back
  // (not lost again, `returns` counts it, lost_reason keeps the last episode).
  bool lost_silent = false;
  int returns = 0;
  // Its RobotState writer lost liveliness at this simulated time and has not
  // written since (a report clears it); `silences` counts such episodes.
  std::optional<Time> silent_since;
  std::string silent_reason;
  int silences = 0;
  RobotMode mode = RobotMode::kIdle;  // Last reported.
  std::string detail;
  Time last_report{};
  double distance_estimated = 0.0;  // Last reported (m).
  double distance_truth = 0.0;      // Summed over the ground-truth samples (m).
  std::optional<Time> final_at;     // First report in a final mode.
  std::optional<Time> aborted_at;   // First report in kAborted.
  // Last reported; in a final mode the robot's final count (it records no
  // more), which the station must hold at the end.
  uint32_t keyframes_recorded = 0;
  // Localisation as the robot reports it: the last state, the losses (reports
  // turning lost) and the time between reports while lost (s).
  LocalisationState localisation = LocalisationState::kOk;
  int losses = 0;
  double time_lost_s = 0.0;
  // The localisation history in brief (after the start): time reported
  // degraded (s), the worst quality figure, when it was first lost.
  double time_degraded_s = 0.0;
  double worst_quality = 1.0;
  std::optional<Time> first_lost_at;
  // The Kinect's calibration as last reported (issue 14 §3).
  CalibrationState calibration = CalibrationState::kNone;
  double calibration_residual = 0.0;
  std::vector<StampedPose2> estimated;  // RobotReport poses, in stamp order.
  std::vector<StampedPose2> truth;      // Ground-truth poses, in stamp order.
};

// Not thread-safe: owned by the thread that feeds it (the app's DDS thread).
class MissionMonitor {
 public:
  // `reachable`: mask of the floor plan's reachable area (evaluation::ReachableArea).
  // REQUIRES: options.robots >= 1, options.coverage_period > 0.
  MissionMonitor(Grid2D<uint8_t> reachable, const MissionMonitorOptions& options);
  MissionMonitor(const MissionMonitor&) = delete;
  MissionMonitor& operator=(const MissionMonitor&) = delete;
  ~MissionMonitor();

  // --- inputs (samples for unknown robot ids are refused or ignored) ---
  // Simulated time now (SimClock); samples coverage when it is due.
  void OnClock(Time now);
  Status OnRobotReport(const RobotReport& report);
  // Tiles of other levels than options.tile_level are ignored (Ok).
  Status OnMapTile(int robot, const MapTile& tile);
  Status OnGroundTruth(int robot, const StampedPose2& pose);
  // The robot's process died or its node stopped: it counts as finished, with
  // the reason kept.
  void OnRobotLost(int robot, std::string reason);
  // Its writer lost liveliness: silent until it reports again, lost once
  // silent for options.silent_grace (simulated); a robot lost that way is
  // taken back by its next report (a stalled machine let the lease lapse; the
  // node was alive). A robot lost through OnRobotLost stays lost.
  void OnRobotSilent(int robot, std::string reason);

  // The start command went out at `now`: coverage time counts from here.
  void Start(Time now);
  // The abort command went out at `now`.
  void MarkAborted(Time now);
  // Takes a last coverage sample at the current time (end of the mission).
  void Finish();

  // --- state ---
  bool started() const { return start_.has_value(); }
  std::optional<Time> start_time() const { return start_; }
  std::optional<Time> abort_time() const { return abort_; }
  Time now() const { return now_; }
  // Simulated seconds since Start() (0 before).
  double elapsed_s() const;
  int robots_seen() const;
  // Every robot has reported in `mode` (last report) — e.g. all idle before the start.
  bool AllIn(RobotMode mode) const;
  // Every robot is final or lost.
  bool AllFinished() const;
  // The mission is over (only once started).
  std::optional<MissionEnd> Done() const;
  // Issue 17 §3: tile_delay after the last final report of a robot, the
  // simulated time from which nothing of the mission changes (in lockstep the
  // simulator holds there: cartomatic-sim --mission-holds); Time() when no
  // robot is final or tile_delay is 0.
  Time SettleTime() const;

  const RobotRecord& robot(int id) const;
  int num_robots() const { return options_.robots; }

  // --- results ---
  // The merged map of every robot's tiles at options.tile_level; empty before
  // the first tile.
  Grid2D<uint8_t> MergedMap() const;
  // Coverage of the reachable area by the tiles of every robot but
  // `excluded` (0 without tiles): what the robots that kept track mapped.
  double CoverageWithout(const std::vector<int>& excluded) const;
  // Robots whose last report says lost (their pose and map are wrong).
  std::vector<int> LostRobots() const;
  // The coverage a mission can claim: of the robots that are not lost
  // (last_coverage() when none is). A lost robot's tiles are a wrong map.
  double TrustedCoverage() const;
  const std::vector<CoverageSample>& coverage() const { return coverage_; }
  // Last sampled coverage fraction (0 before any sample).
  double last_coverage() const { return coverage_.empty() ? 0.0 : coverage_.back().fraction; }
  // Simulated seconds since Start() of the first coverage sample at or above
  // `fraction`; nullopt if never reached.
  std::optional<double> TimeToCoverage(double fraction) const;
  // Each estimate with the truth at its stamp (see max_truth_gap).
  std::vector<TrajectoryPair> PairedTrajectory(int robot) const;
  TrajectoryError TrajectoryErrorOf(int robot) const;
  // Largest distance (m) of the robot's true position from where it was at
  // `since` (the first truth sample at or after it), over the later samples; 0
  // without samples.
  double MovementAfter(int robot, Time since) const;

 private:
  void SampleCoverage();
  // Issue 17 §3: merges the held tiles stamped <= `until` (all: nullopt).
  Status ApplyHeldTiles(std::optional<Time> until);
  bool ValidRobot(int robot) const { return robot >= 0 && robot < options_.robots; }

  MissionMonitorOptions options_;
  Grid2D<uint8_t> reachable_;
  std::unique_ptr<node::FleetMap> fleet_map_;  // Created with the first tile's resolution.
  std::vector<RobotRecord> robots_;
  std::vector<CoverageSample> coverage_;
  Time now_{};
  std::optional<Time> start_;
  std::optional<Time> abort_;
  Time next_coverage_{};
  bool tiles_changed_ = true;                        // Since the last coverage sample.
  std::vector<std::pair<int, MapTile>> held_tiles_;  // Issue 17 §3: by arrival.
  std::optional<Time> sample_at_;                    // The sample being taken (not now_).
};

}  // namespace cartomatic::mission

#endif  // CARTOMATIC_ROBOT_MISSION_MISSION_MONITOR_H_
