// One MiniRex's on-board software without its transport: Slam-O-matic (paper
// §II), multi-robot frontier exploration with MinPos (§V), 4D A* planning (§VI),
// trajectory following and the mission state machine (§VII). minirex-node wires
// it to DDS; tests drive it in-process from the simulator.
//
// Everything is driven by the stamps of the data it is given (simulated or
// hardware time), never by a clock of its own, so a run is reproducible.
//
// RobotNode is the facade that wires the parts, each with its own header and
// tests: PeerTable (who is in the ranks) and DropPeerReturns (returns off
// peers' bodies, before SLAM); MapBroadcaster (tiles and keyframes out);
// MissionController (the mode, the goal and the rules that change them);
// BlockedRecovery (backing a wedged robot off); StageWaypoint (far goals in
// stages). Here remain SLAM with its velocity and distance estimates, the
// fleet's view of the merged map, allocation and planning, following, and the
// clock-restart rebasing.
#ifndef CARTOMATIC_ROBOT_NODE_ROBOT_NODE_H_
#define CARTOMATIC_ROBOT_NODE_ROBOT_NODE_H_

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robot/control/trajectory_follower.h"
#include "robot/exploration/allocator.h"
#include "robot/exploration/target_selection.h"
#include "robot/node/blocked_recovery.h"
#include "robot/node/calibration_phase.h"
#include "robot/node/fleet_map.h"
#include "robot/node/localisation_monitor.h"
#include "robot/node/map_broadcaster.h"
#include "robot/node/mission_controller.h"
#include "robot/node/object_outbox.h"
#include "robot/node/object_reporter.h"
#include "robot/node/peer_filter.h"
#include "robot/node/peer_table.h"
#include "robot/node/relocaliser.h"
#include "robot/node/rgbd_journal.h"
#include "robot/node/rgbd_keyframer.h"
#include "robot/node/wheel_odometry.h"
#include "robot/planning/lattice_planner.h"
#include "robot/slam/slam_o_matic.h"
#include "shared/core/fleet.h"
#include "shared/core/objects.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct RobotNodeOptions {
  // Mapping and localisation (robot/slam). Issue 14: `{"slam": {"sub_cell_points":
  // true, "min_point_spacing": 0.0}}` meets the hospital's 3D targets in every
  // run measured, but is not the default yet: with the fleet's traffic rules
  // (scale12) it let a robot's estimate jump 0.26 m unnoticed in
  // RobotNodeTest.ThreeRobotsExploreASmallBuilding (docs/slam.md "Sub-cell hit points").
  slam::SlamOptions slam;
  // The matcher's initial guess: "wheels" (the tracks' increments, see
  // wheel_odometry.h) or "none" (constant velocity, the paper's odometry-free
  // prediction, which loses track in corridors with hidden ends).
  std::string prediction = "wheels";
  WheelOdometryOptions odometry;
  MapBroadcasterOptions broadcast;  // Tiles (share_level, tile_period), keyframes.
  // Obstacle threshold for exploration; its robot_radius is not used: frontiers
  // take planner.inflation_radius, the plans' footprint (one setting).
  exploration::ExplorationMapOptions map;
  exploration::TargetSelectionOptions targets;  // Frontier clustering.
  exploration::FrontierBlacklistOptions blacklist;
  std::string strategy = "minpos";  // Allocator: minpos, nearest or greedy.
  exploration::AllocatorOptions allocator;
  planning::LatticePlannerOptions planner;      // 4D A* on the merged map.
  control::TrajectoryFollowerOptions follower;  // Pure pursuit and safety stops.
  // The state machine: replan_period, reselect_period, progress_*, max_failures,
  // no_frontier_grace, home_tolerance, battery_return_soc, return_*, stale_timeout,
  // growth_*, default_time_limit (top-level keys in the config file).
  MissionControllerOptions mission;
  PeerTableOptions peers;           // Who is in the ranks (peer_timeout in the config).
  PeerFilterOptions peer_filter;    // Returns off peers' bodies (not in the config).
  BlockedRecoveryOptions recovery;  // blocked_timeout, recovery_speed, recovery_time.
  // Knowing when it is lost (docs/node.md): the monitor's thresholds and the
  // relocalisation's search (config keys "localisation" and "relocalisation").
  LocalisationMonitorOptions localisation;
  RelocaliserOptions relocalisation;
  // RGB-D keyframes for the station's 3D map (issue 14 §4; config key
  // "rgbd_keyframes"): motion thresholds, rate cap, max_width.
  RgbdKeyframerOptions rgbd_keyframes;
  // The full-resolution RGB-D keyframes kept for the end-of-run upload
  // (issue 14 §4; config key "rgbd_journal"; rgbd_journal.h).
  RgbdJournalOptions rgbd_journal;
  // Issue 14 §3: with RGB-D on (Kinect frames arrive), the robot calibrates
  // its Kinect against its LIDAR at the mission's start, turning in place,
  // before exploring (calibration_phase.h; the LIDAR mount is slam's
  // sensor_in_robot). Off: no calibration, the nominal mount.
  bool rgbd = false;
  CalibrationPhaseOptions calibration;
  // Issue 16: object detection on the RGB-D keyframes (config key
  // "objects"; object_reporter.h). Runs once a model is set
  // (RobotNode::SetObjectClassifier).
  ObjectReporterOptions objects;
  // Issue 16 §4: the detections' queue to the station and its crop cap
  // (object_outbox.h).
  ObjectOutboxOptions object_outbox;
};

// Validates the options (periods positive, strategy known, planner lattice valid).
Status ValidateRobotNodeOptions(const RobotNodeOptions& options);

// The node's own counters, beyond what it reports to the fleet (logs, tests, benches).
struct NodeDiagnostics {
  int goals_reached = 0;
  int goals_failed = 0;
  int recoveries = 0;          // Times the robot backed off a blocked position.
  int plans = 0;               // Lattice plans run (PlanToGoal).
  int paths_kept = 0;          // Replan checks that kept the path (still clear, docs/planning.md).
  int64_t beams_on_peers = 0;  // LIDAR returns dropped because they hit another robot.
  control::FollowerState follower = control::FollowerState::kIdle;  // Last control step.
  int losses = 0;                   // Times the localisation monitor declared the robot lost.
  int relocalisations = 0;          // Accepted relocalisations.
  int relocalisation_searches = 0;  // Wide searches run while lost.
  double time_lost = 0.0;           // Scan time spent lost (s), the current loss included.
  int scans_not_inserted = 0;       // Scans matched with insertions off (after a bad scan).
};

// Not thread-safe: owned by one thread (minirex-node's DDS thread).
class RobotNode {
 public:
  // REQUIRES: ValidateRobotNodeOptions(options).ok(). `start` is the robot's
  // known pose in the mission frame.
  RobotNode(int robot, const Pose2& start, const RobotNodeOptions& options);
  RobotNode(const RobotNode&) = delete;
  RobotNode& operator=(const RobotNode&) = delete;
  ~RobotNode();

  // --- sensors ---
  void OnScan(const LaserScan& scan);
  void OnBattery(const BatteryState& battery);
  // Wheel odometry (TrackOdometry at 50 Hz): the scan matcher's initial guess
  // while the robot turns in place (see options.prediction).
  void OnOdometry(const TrackOdometry& odometry);
  // Front ultrasonic range (m, nullopt: no echo) and bumper.
  void OnProximity(std::optional<double> front_range, bool bumper);

  // --- RGB-D (issue 14) ---
  // A Kinect frame (RgbdImage): kept as the latest and queued for the
  // consumers (calibration, the 3D map), at most kRgbdQueueCapacity frames,
  // the oldest dropped (and counted) beyond.
  static constexpr size_t kRgbdQueueCapacity = 8;
  void OnRgbdFrame(const RgbdFrame& frame);
  const std::optional<RgbdFrame>& latest_rgbd_frame() const { return latest_rgbd_; }
  // Drains the queue, oldest first.
  std::vector<RgbdFrame> TakeRgbdFrames();
  int64_t rgbd_frames_received() const { return rgbd_received_; }
  int64_t rgbd_frames_dropped() const { return rgbd_dropped_; }

  // --- RGB-D keyframes (issue 14 §4) ---
  // Every frame OnRgbdFrame takes is also a candidate RGB-D keyframe, placed
  // at the SLAM pose interpolated to its stamp once the next scan is in
  // (rgbd_keyframer.h); frames it refuses are counted in its stats.
  // The selected RGB-D keyframes (decimated) for the station, oldest first.
  std::vector<RgbdKeyframe> TakeRgbdKeyframes();
  // The last selected keyframe at full resolution (a local journal's feed).
  std::optional<RgbdKeyframe> TakeFullResolutionRgbdKeyframe();
  const RgbdKeyframerStats& rgbd_keyframe_stats() const { return rgbd_keyframer_.stats(); }
  // The end-of-run flush (rgbd_journal.h): TakeRgbdKeyframes journals each
  // keyframe's full-resolution copy; once the node records no more (a final
  // mode), this hands them out at the journal's byte rate, `now` being the
  // link's (wall) time. Empty while the mission runs.
  std::vector<RgbdKeyframe> TakeRgbdUpload(Time now);
  const RgbdJournalStats& rgbd_journal_stats() const { return rgbd_journal_.stats(); }

  // --- fleet ---
  void OnPeerState(const PeerState& peer);
  // The peer's writer is gone (DDS liveliness lost): out of the ranks now.
  void OnPeerLost(int robot);
  Status OnPeerTile(int robot, const MapTile& tile);
  Status OnCommand(const MissionCommand& command, Time now);
  // Issue 19: an operator's goal (a ROS 2 goal pose the bridge forwards as a
  // GoalCommand; docs/node.md "Operator goals"), mission frame: the robot
  // plans to it and drives there, reports it as its target, then explores
  // again. Refused (an error, and the reason in status().detail) unless
  // exploring, outside the fleet's merged map, or unreachable (no plan now).
  Status OnGoal(const Eigen::Vector2d& point, Time now);

  // --- control, at the control rate (20 Hz) ---
  // Runs the state machine, allocates and plans when needed and returns the
  // track speeds to command.
  control::TrackCommand Tick(Time now);

  // --- outputs ---
  // The robot's report of itself; the path is the whole planned path (the wire
  // sub-samples it).
  RobotStatus status() const;
  NodeDiagnostics diagnostics() const;
  // Changed tiles of the own map at share_level, due every tile_period (the
  // first call after a start returns every tile).
  std::vector<MapTile> TakeTiles(Time now);
  std::vector<Keyframe> TakeKeyframes();
  // False once the robot is in a final mode (done, aborted, stuck, failed:
  // IsFinal): it records no keyframe until a new mission, so that what it has
  // recorded by then is its final count, which the node announces at once
  // (docs/node.md "Keeping the keyframes").
  bool recording_keyframes() const { return !IsFinal(mission_.mode()); }

  RobotMode mode() const { return mission_.mode(); }
  const Pose2& pose() const { return slam_.pose(); }
  const slam::SlamOMatic& slam() const { return slam_; }
  const LocalisationMonitor& localisation() const { return monitor_; }
  // What the last matched scan said (for tests and benches).
  const LocalisationEvidence& last_localisation_evidence() const { return last_evidence_; }
  // The last scan's SLAM step (prediction, match score and confidence).
  const slam::SlamUpdate& last_slam_update() const { return last_update_; }
  // The merged map at share_level: own tiles as of the last broadcast or
  // allocation, peers' as received.
  Grid2D<uint8_t> MergedMap() const { return fleet_.Merge(); }

  // --- RGB-D calibration (issue 14 §3) ---
  // A Kinect frame for the calibration phase (RobotNode::OnRgbdFrame hands
  // each frame here); ignored unless the phase is running.
  void OnCalibrationFrame(const RgbdFrame& frame);
  // The extrinsic the RGB-D keyframes use: the calibrated one when the
  // calibration succeeded, else the nominal prior.
  const Eigen::Isometry3d& camera_in_robot() const { return calibration_.camera_in_robot(); }
  const CalibrationPhase& calibration() const { return calibration_; }

  // --- Objects (issue 16 §4) ---
  // The detector (robot/perception) queues what it saw in an RGB-D frame,
  // numbered and crop-capped by the outbox (object_outbox.h); minirex-node
  // publishes what TakeObjectDetections returns at every clock.
  void QueueObjectDetections(std::vector<ObjectDetection> detections);
  std::vector<ObjectDetection> TakeObjectDetections() { return object_outbox_.Take(); }
  const ObjectOutboxStats& object_outbox_stats() const { return object_outbox_.stats(); }

 private:
  control::TrackCommand Step(Time now);  // Tick without the bookkeeping.
  void AddScanToSlam(const LaserScan& scan);
  // One scan while lost: the relocaliser's turn; resumes on an accepted pose.
  void Relocalise(const LaserScan& scan, const std::optional<Pose2>& wheels);
  void RebaseTime(Duration shift);
  // The merged map with the own and every driving peer's footprint cleared
  // and every parked peer's footprint an obstacle; with standing_peers_block,
  // so is a driving peer's that has stood still for peers.standing_time
  // (robot_node_fleet.cpp). Leaves the obstacle peers in view_obstacles_.
  Grid2D<uint8_t> FleetView(Time now, bool standing_peers_block = true);
  // A plan from `start` on `view` (its planner grid `passable`) failed with
  // `why`: park beside a start walled in by parked peers (and plan there),
  // hold for peers standing in the way, or give the goal up. The result of
  // the plan there, false otherwise. REQUIRES: mission_.goal().
  // The lower-id peer this robot gives way to: a driving one within 2 m,
  // the two heading at each other (robot_node_fleet.cpp), or nullopt.
  std::optional<int> YieldTo(Time now) const;
  // No progress on the way home within 3 m of a start that parked peers wall
  // in (a plan found a way the robot cannot drive: the gap between two of
  // them): park where it stands, if 0.5 m clear of every peer. True if so.
  bool ParkBesideWalledInStart(Time now);
  bool OnPlanFailed(Time now, const Grid2D<uint8_t>& view, const Grid2D<uint8_t>& passable,
                    const Eigen::Vector2d& start, const std::string& why);
  // Runs the allocator and tells the mission controller what it found.
  void SelectFrontier(Time now);
  // Plans from the current pose to the mission's goal; false if it cannot (a
  // failure gives the goal up). `view`: FleetView(now) if already built.
  bool PlanToGoal(Time now, const Grid2D<uint8_t>* view = nullptr);
  // At the replan period: whether the current path still holds (the same goal,
  // the follower on it, every sample ahead clear on a fresh fleet view); if
  // not, the caller plans afresh, with the fleet view left in `*view` when the
  // check built one. docs/planning.md "When the node re-plans".
  bool KeepPath(Time now, std::optional<Grid2D<uint8_t>>* view);
  // The mission controller's GiveUpGoal and GoHome, with the path they imply.
  void GiveUpGoal(Time now, const std::string& why);
  void GoHome(Time now, std::string why);
  control::TrackCommand Stop();

  int robot_;
  RobotNodeOptions options_;
  slam::SlamOMatic slam_;
  WheelOdometry odometry_;
  FleetMap fleet_;
  PeerTable peers_;
  MapBroadcaster broadcaster_;
  BlockedRecovery recovery_;
  MissionController mission_;
  std::unique_ptr<exploration::FrontierAllocator> allocator_;
  control::TrajectoryFollower follower_;

  // The peers that were obstacles in the last FleetView: parked, or driving
  // and standing still.
  struct ViewObstacle {
    int robot = 0;
    Eigen::Vector2d position = Eigen::Vector2d::Zero();
    bool drives = false;  // Exploring or returning (standing still), not parked.
  };
  std::vector<ViewObstacle> view_obstacles_;

  planning::Trajectory path_;
  bool planned_to_waypoint_ = false;  // path_ ends at a stage waypoint, not at the goal.
  Eigen::Vector2d planned_goal_ =
      Eigen::Vector2d::Zero();     // The mission goal path_ was planned for.
  int plans_ = 0;                  // NodeDiagnostics::plans.
  int paths_kept_ = 0;             // NodeDiagnostics::paths_kept.
  std::string last_plan_failure_;  // The planner's message when PlanToGoal failed.
  // Issue 19: what became of the last operator goal (refused, reached), shown
  // as the state's detail until goal_report_until_ so that the 5 Hz state
  // carries it even when the next allocation writes its own detail at once.
  void ReportGoal(Time now);
  std::string goal_report_;
  Time goal_report_until_{};
  Time last_plan_{};

  Time last_tick_{};
  bool ticked_ = false;
  Pose2 last_pose_;
  Time last_pose_stamp_{};
  slam::SlamUpdate last_update_;
  double linear_velocity_ = 0.0;
  double angular_velocity_ = 0.0;
  double distance_ = 0.0;
  Eigen::Vector2d distance_anchor_ = Eigen::Vector2d::Zero();
  control::TrackCommand last_command_;
  double state_of_charge_ = 1.0;
  std::optional<double> front_range_;
  bool bumper_ = false;
  control::FollowerState follower_state_ = control::FollowerState::kIdle;
  int64_t beams_on_peers_ = 0;
  LocalisationMonitor monitor_;
  LocalisationEvidence last_evidence_;
  Relocaliser relocaliser_;
  Pose2 last_good_pose_;  // The last pose the monitor called ok.
  // The wheels' pose at that scan: a loss after a long degraded spell (open
  // space) resumes from the last good pose moved on by the wheels since.
  std::optional<Pose2> last_good_wheels_;
  // The estimates of the last jump_window + 1 s (stamp, pose, wheels): the
  // oldest is from before anything the monitor's rules look at, so when it is
  // newer than the last ok pose (a long degraded spell) a loss resumes there.
  struct RecentPose {
    Time stamp;
    Pose2 pose;
    std::optional<Pose2> wheels;
  };
  std::deque<RecentPose> recent_poses_;
  Time last_good_stamp_{};
  int relocalisations_ = 0;
  double time_lost_ = 0.0;  // Closed losses (s).
  Time lost_stamp_{};       // Last scan stamp while lost.
  int scans_not_inserted_ = 0;
  // RGB-D keyframes (issue 14 §4). The extrinsic they carry: the nominal
  // mount until the robot calibrates its camera (robot/perception).
  RgbdKeyframer rgbd_keyframer_;
  RgbdJournal rgbd_journal_;
  Eigen::Isometry3d RgbdKeyframeMount() const;

  // RGB-D (issue 14).
  std::optional<RgbdFrame> latest_rgbd_;
  std::deque<RgbdFrame> rgbd_queue_;
  int64_t rgbd_received_ = 0;
  int64_t rgbd_dropped_ = 0;
  CalibrationPhase calibration_;  // Issue 14 §3.

 public:
  // --- objects (issue 16) ---
  // Object detection and classification on every RGB-D keyframe on its way
  // out (TakeRgbdKeyframes), with the last scan's LIDAR points; off until a
  // model is set. What it finds goes to the object outbox
  // (QueueObjectDetections; minirex-node publishes TakeObjectDetections).
  void SetObjectClassifier(std::shared_ptr<const perception::ObjectClassifier> classifier);
  bool detects_objects() const { return objects_.has_value(); }
  // Zeros while off.
  ObjectReporterStats object_stats() const {
    return objects_ ? objects_->stats() : ObjectReporterStats{};
  }
  // Every classified candidate and its outcome (ObjectReporterOptions::
  // keep_records; empty while off).
  const std::vector<ObjectCandidateRecord>& object_records() const {
    static const std::vector<ObjectCandidateRecord> kNone;
    return objects_ ? objects_->records() : kNone;
  }

 private:
  std::optional<ObjectReporter> objects_;
  // The last scans (kRecentScans of mission time), for the LIDAR's view of
  // the objects: each keyframe takes the scan nearest its frame's stamp, not
  // the last one (objects8: a keyframe is handed over up to a second after
  // its frame; the robot turned meanwhile and the veto saw beams through
  // real chairs).
  std::deque<LaserScan> recent_scans_;
  ObjectOutbox object_outbox_;  // Issue 16 §4.
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_ROBOT_NODE_H_
