#include "robot/node/robot_node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "robot/exploration/frontiers.h"
#include "robot/node/path_staging.h"
#include "robot/planning/trajectory.h"
#include "shared/core/distance_map.h"

namespace cartomatic::node {
namespace {

// Issue 14 §3: the calibration phase runs only with RGB-D on, against this
// robot's LIDAR mount.
CalibrationPhaseOptions CalibrationPhaseOptionsFor(const RobotNodeOptions& options) {
  CalibrationPhaseOptions o = options.calibration;
  o.enabled = options.rgbd && options.calibration.enabled;
  return o;
}

// The fit's options: this robot's LIDAR mount, the nominal camera mount as
// the prior, every pixel of the mission's 160 x 120 frames.
perception::CalibrationOptions CalibrationFitOptionsFor(const RobotNodeOptions& options) {
  perception::CalibrationOptions o;
  o.lidar_in_robot = options.slam.sensor_in_robot;
  o.pixel_stride = 1;
  return o;
}

// Obstacles for the planner: known cells at or above the exploration threshold.
// Unknown space is not an obstacle (the goal is a frontier, next to unknown
// space); the robot re-plans as it sees more and the follower's safety stops
// guard against what the map does not show yet.
Grid2D<uint8_t> KnownObstacles(const Grid2D<uint8_t>& merged, int occupied_percent) {
  Grid2D<uint8_t> obstacles(merged.limits(), 0);
  for (size_t k = 0; k < merged.data().size(); ++k) {
    const uint8_t v = merged.data()[k];
    obstacles.data()[k] = v != kUnknownCell && v >= occupied_percent;
  }
  return obstacles;
}

}  // namespace

Status ValidateRobotNodeOptions(const RobotNodeOptions& o) {
  if (o.prediction != "wheels" && o.prediction != "none") {
    return InvalidArgumentError("prediction \"" + o.prediction + "\" is neither wheels nor none");
  }
  if (!(o.odometry.track_separation > 0.0)) {
    return InvalidArgumentError("odometry.track_separation must be positive");
  }
  // Issue 14 §3.
  if (o.calibration.views < 1 || !(o.calibration.turn_rate > 0.0) ||
      o.calibration.budget <= Duration::zero() || o.calibration.settle < Duration::zero()) {
    return InvalidArgumentError(
        "calibration: views must be >= 1, turn_rate and budget positive, settle >= 0");
  }
  if (o.broadcast.share_level < 0 || o.broadcast.share_level > 4) {
    return InvalidArgumentError("share_level " + std::to_string(o.broadcast.share_level) +
                                " outside 0..4");
  }
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"replan_period", o.mission.replan_period},
        {"reselect_period", o.mission.reselect_period},
        {"tile_period", o.broadcast.tile_period},
        {"progress_timeout", o.mission.progress_timeout},
        {"home_tolerance", o.mission.home_tolerance},
        {"return_speed", o.mission.return_speed},
        {"peer_timeout", o.peers.timeout},
        {"peer_standing_time", o.peers.standing_time},
        {"max_hold", o.mission.max_hold},
        {"blocked_timeout", o.recovery.blocked_timeout},
        {"recovery_speed", o.recovery.speed},
        {"recovery_time", o.recovery.duration},
        {"stale_timeout", o.mission.stale_timeout},
        {"growth_area", o.mission.growth_area}}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return InvalidArgumentError(std::string(name) +
                                  " must be a positive number of seconds/metres");
    }
  }
  if (o.mission.max_failures < 1) return InvalidArgumentError("max_failures must be at least 1");
  if (o.mission.default_time_limit <= Duration::zero()) {
    return InvalidArgumentError("default_time_limit must be positive");
  }
  Result<std::unique_ptr<exploration::FrontierAllocator>> allocator =
      exploration::CreateAllocator(o.strategy, o.allocator);
  if (!allocator.ok()) return allocator.status();
  CARTO_RETURN_IF_ERROR(ValidateLocalisationMonitorOptions(o.localisation));
  CARTO_RETURN_IF_ERROR(ValidateRelocaliserOptions(o.relocalisation));
  CARTO_RETURN_IF_ERROR(ValidateRgbdKeyframerOptions(o.rgbd_keyframes));  // Issue 14 §4.
  CARTO_RETURN_IF_ERROR(ValidateRgbdJournalOptions(o.rgbd_journal));
  CARTO_RETURN_IF_ERROR(ValidateObjectReporterOptions(o.objects));      // Issue 16.
  CARTO_RETURN_IF_ERROR(ValidateObjectOutboxOptions(o.object_outbox));  // Issue 16 §4.
  return planning::ValidateLatticeOptions(o.planner.lattice);
}

RobotNode::RobotNode(int robot, const Pose2& start, const RobotNodeOptions& options)
    : robot_(robot),
      options_(options),
      slam_(options.slam, start),
      odometry_(options.odometry),
      fleet_(robot, options.slam.resolution * (1 << options.broadcast.share_level)),
      peers_(robot, options.peers),
      broadcaster_(robot, options.broadcast, options.slam.sensor_in_robot, &slam_.mutable_grid(),
                   &fleet_),
      recovery_(options.recovery),
      mission_(robot, start, options.mission, options.blacklist),
      follower_(options.follower),
      last_pose_(start),
      distance_anchor_(start.translation()),
      monitor_(options.localisation),
      relocaliser_(options.relocalisation, options.slam.matcher),
      last_good_pose_(start),
      rgbd_keyframer_(options.rgbd_keyframes),
      rgbd_journal_(options.rgbd_journal),
      calibration_(CalibrationPhaseOptionsFor(options), CalibrationFitOptionsFor(options)),
      object_outbox_(options.object_outbox) {
  const Status valid = ValidateRobotNodeOptions(options);
  CARTO_CHECK(valid.ok());
  allocator_ = std::move(exploration::CreateAllocator(options.strategy, options.allocator).value());
}

RobotNode::~RobotNode() = default;

void RobotNode::OnScan(const LaserScan& scan) {
  calibration_.OnScan(scan);  // Issue 14 §3: kept while calibrating.
  if (objects_) {             // Issue 16: the LIDAR's view of the objects, 3 s of scans.
    recent_scans_.push_back(scan);
    while (recent_scans_.front().stamp < scan.stamp - std::chrono::seconds(3)) {
      recent_scans_.pop_front();
    }
  }
  // Issue 17 §3: each peer's body predicted to the scan's time (peer_filter.h).
  std::vector<PeerBody> peers;
  for (const PeerState& peer : peers_.Active(scan.stamp)) {
    peers.push_back(PredictPeerBody(peer, scan.stamp, options_.peer_filter));
  }
  if (peers.empty()) {
    AddScanToSlam(scan);
    return;
  }
  const PeerFilterResult filtered =
      DropPeerReturns(scan, slam_.pose() * options_.slam.sensor_in_robot, peers);
  beams_on_peers_ += filtered.dropped;
  AddScanToSlam(filtered.scan);
}

void RobotNode::AddScanToSlam(const LaserScan& scan) {
  const std::optional<Pose2> wheels =
      options_.prediction == "wheels" ? odometry_.At(scan.stamp) : std::nullopt;
  if (monitor_.lost()) {
    Relocalise(scan, wheels);
    return;
  }
  // Keyframes go into the map only while the last scan was not bad and the
  // robot is not lost (a bad scan's successor is withheld; docs/node.md), and
  // none once the robot is in a final mode: what it recorded is then complete
  // and announced (docs/node.md "Keeping the keyframes").
  const bool after_bad_scan = monitor_.assessment().last == ScanVerdict::kBad;
  slam_.set_insertions(!after_bad_scan && recording_keyframes());
  const slam::SlamUpdate& u = last_update_ = slam_.AddScan(scan, wheels);
  if (after_bad_scan) ++scans_not_inserted_;
  if (slam_.scans() > 1) {
    // The points the match used (the far ones too in open space).
    const std::vector<Eigen::Vector2f> points = slam_.ScanPoints(scan, u.match_range);
    const MapAgreement agreement = MeasureMapAgreement(slam_.grid(), slam_.distance_map(), points,
                                                       u.pose, options_.localisation.near_distance);
    LocalisationEvidence e;
    e.stamp = scan.stamp;
    e.points = static_cast<int>(points.size());
    e.match_score = u.match.score;
    e.known_points = agreement.known();
    e.near_fraction = agreement.near_fraction();
    e.translation_slope = u.match.translation_slope;
    if (u.odometry) {
      e.odometry_offset = u.pose.translation() - u.predicted.translation();
      e.odometry_turn = NormalizeAngle(u.pose.theta() - u.predicted.theta());
    }
    last_evidence_ = e;
    monitor_.Observe(e);
    if (monitor_.lost()) {
      // Back to the last trusted pose, moved on by the wheels since (dead
      // reckoning: the bad scans' estimate is worthless, and after a long
      // degraded spell the last good pose alone is metres behind); the search
      // is centred there.
      Pose2 from = last_good_pose_;
      std::optional<Pose2> from_wheels = last_good_wheels_;
      if (!recent_poses_.empty() && recent_poses_.front().stamp > last_good_stamp_) {
        from = recent_poses_.front().pose;
        from_wheels = recent_poses_.front().wheels;
      }
      recent_poses_.clear();
      const Pose2 resume = wheels && from_wheels ? from * Between(*from_wheels, *wheels) : from;
      relocaliser_.Start(resume, scan.stamp);
      slam_.Relocalise(resume, scan.stamp, wheels);
      lost_stamp_ = scan.stamp;
      path_.clear();
      follower_.SetTrajectory({});
      mission_.Note(monitor_.assessment().reason);
      last_pose_ = resume;
      last_pose_stamp_ = scan.stamp;
      return;
    }
    if (monitor_.state() == LocalisationState::kOk) {
      last_good_pose_ = u.pose;
      last_good_wheels_ = wheels;
      last_good_stamp_ = scan.stamp;
    }
    recent_poses_.push_back({scan.stamp, u.pose, wheels});
    while (ToSeconds(scan.stamp) - ToSeconds(recent_poses_.front().stamp) >
           options_.localisation.jump_window + 1.0) {
      recent_poses_.pop_front();
    }
  }
  if (last_pose_stamp_ != Time() && scan.stamp > last_pose_stamp_) {
    const double dt = ToSeconds(scan.stamp) - ToSeconds(last_pose_stamp_);
    const double step = (u.pose.translation() - last_pose_.translation()).norm();
    const double turn = NormalizeAngle(u.pose.theta() - last_pose_.theta());
    // Exponential smoothing over a few scans: the estimates are for the
    // operator and the planner's start speed, not for control.
    constexpr double kAlpha = 0.3;
    linear_velocity_ += kAlpha * (step / dt - linear_velocity_);
    angular_velocity_ += kAlpha * (turn / dt - angular_velocity_);
  }
  // Distance in steps of at least 5 cm: summing every scan's step would add the
  // estimate's jitter (a centimetre per scan at 40 Hz) to the distance.
  const double moved = (u.pose.translation() - distance_anchor_).norm();
  if (moved >= 0.05) {
    distance_ += moved;
    distance_anchor_ = u.pose.translation();
  }
  last_pose_ = u.pose;
  last_pose_stamp_ = scan.stamp;
  if (u.inserted) broadcaster_.AddKeyframe(scan, u.pose);
  // The nearest LIDAR keyframe is the latest one recorded (seq 0 before any).
  const uint32_t recorded = broadcaster_.keyframes_recorded();
  rgbd_keyframer_.OnPose(scan.stamp, u.pose, recorded > 0 ? recorded - 1 : 0, RgbdKeyframeMount());
}

void RobotNode::Relocalise(const LaserScan& scan, const std::optional<Pose2>& wheels) {
  if (lost_stamp_ != Time() && scan.stamp > lost_stamp_) {
    time_lost_ += ToSeconds(scan.stamp) - ToSeconds(lost_stamp_);
  }
  lost_stamp_ = scan.stamp;
  const std::vector<Eigen::Vector2f> points = slam_.ScanPoints(scan);
  const RelocalisationStep step =
      relocaliser_.OnScan(scan.stamp, points, slam_.grid(), slam_.distance_map(), wheels);
  last_pose_stamp_ = scan.stamp;
  if (!step.accepted) {
    const double lost_for = ToSeconds(scan.stamp) - ToSeconds(relocaliser_.lost_at());
    const double limit = options_.relocalisation.max_time_lost;
    if (limit > 0.0 && lost_for > limit && mission_.on_mission()) {
      char buffer[160];
      std::snprintf(buffer, sizeof(buffer),
                    "lost for %.0f s and not relocalised (%d searches, %d ambiguous): the pose "
                    "and the map are not trusted",
                    lost_for, relocaliser_.searches(), relocaliser_.ambiguous_searches());
      mission_.Fail(buffer);
    }
    return;
  }
  slam_.Relocalise(step.pose, scan.stamp, wheels);
  rgbd_keyframer_.ResetPose();  // No RGB-D pose interpolated across the jump.
  monitor_.Relocalised();
  last_good_pose_ = step.pose;  // Accepted after its confirming scans.
  last_good_wheels_ = wheels;
  last_good_stamp_ = scan.stamp;
  ++relocalisations_;
  last_pose_ = step.pose;
  distance_anchor_ = step.pose.translation();
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "relocalised (%.0f %% on walls, %.3f m)",
                100.0 * step.near_fraction, step.score);
  mission_.Note(buffer);
}

void RobotNode::OnOdometry(const TrackOdometry& odometry) { odometry_.Add(odometry); }

void RobotNode::OnBattery(const BatteryState& battery) {
  state_of_charge_ = battery.state_of_charge;
}

void RobotNode::OnProximity(std::optional<double> front_range, bool bumper) {
  front_range_ = front_range;
  bumper_ = bumper;
}

void RobotNode::OnPeerState(const PeerState& peer) { peers_.Update(peer); }

void RobotNode::OnPeerLost(int robot) { peers_.MarkLost(robot); }

Status RobotNode::OnPeerTile(int robot, const MapTile& tile) {
  if (robot == robot_) return Status::Ok();  // Our own tiles come back over DDS.
  if (tile.level != options_.broadcast.share_level) {
    return InvalidArgumentError("map tile of robot " + std::to_string(robot) + " at level " +
                                std::to_string(tile.level) + ", the fleet shares level " +
                                std::to_string(options_.broadcast.share_level));
  }
  return fleet_.Update(robot, tile);
}

Status RobotNode::OnCommand(const MissionCommand& command, Time now) {
  // Issue 17 §6: a placement is for the launcher, which restarts this node.
  if (!command.Addresses(robot_) || command.kind == MissionCommandKind::kPlace) {
    return Status::Ok();
  }
  if (command.kind == MissionCommandKind::kStart && command.strategy && !mission_.on_mission()) {
    Result<std::unique_ptr<exploration::FrontierAllocator>> allocator =
        exploration::CreateAllocator(*command.strategy, options_.allocator);
    if (!allocator.ok()) return allocator.status();
    allocator_ = std::move(allocator).value();
  }
  CARTO_RETURN_IF_ERROR(mission_.OnCommand(command, now));
  switch (command.kind) {
    case MissionCommandKind::kStart:
    case MissionCommandKind::kAbort:
    case MissionCommandKind::kStopRobot:
      path_.clear();
      follower_.SetTrajectory({});
      break;
    case MissionCommandKind::kReturnHome:  // A new home goal.
      path_.clear();
      PlanToGoal(now);
      break;
    case MissionCommandKind::kPlace:
      break;
  }
  return Status::Ok();
}

Status RobotNode::OnGoal(const Eigen::Vector2d& point, Time now) {
  char where[64];
  std::snprintf(where, sizeof where, "(%.2f, %.2f)", point.x(), point.y());
  const std::string name = std::string("operator goal ") + where;
  auto refuse = [&](Status why) {
    if (mission_.on_mission()) {
      mission_.Note(name + " refused: " + why.message());
      ReportGoal(now);
    }
    return why;
  };
  if (mission_.mode() != RobotMode::kExploring || !std::isfinite(point.x()) ||
      !std::isfinite(point.y())) {
    return refuse(mission_.SetOperatorGoal(now, point));  // Its error; nothing changes.
  }
  // Checked before the goal is taken: a refused goal leaves the current one.
  const MapLimits limits = fleet_.Merge().limits();
  if (limits.num_cells() == 0 || !limits.Contains(point)) {
    char box[128];
    std::snprintf(box, sizeof box, "outside the fleet's map (x %.2f..%.2f, y %.2f..%.2f m)",
                  limits.origin().x(), limits.origin().x() + limits.width() * limits.resolution(),
                  limits.origin().y(), limits.origin().y() + limits.height() * limits.resolution());
    return refuse(OutOfRangeError(box));
  }
  if (Status s = mission_.SetOperatorGoal(now, point); !s.ok()) return refuse(s);
  path_.clear();
  follower_.SetTrajectory({});
  if (!PlanToGoal(now)) {  // PlanToGoal gave it up (exploring again).
    return refuse(FailedPreconditionError("unreachable (" + last_plan_failure_ + ")"));
  }
  return Status::Ok();
}

void RobotNode::ReportGoal(Time now) {
  goal_report_ = mission_.detail();
  goal_report_until_ = now + std::chrono::seconds(2);
}

control::TrackCommand RobotNode::Stop() {
  follower_.SetTrajectory({});
  follower_state_ = control::FollowerState::kIdle;
  recovery_.Cancel();
  return control::TrackCommand{};
}

std::vector<MapTile> RobotNode::TakeTiles(Time now) { return broadcaster_.TakeTiles(now); }

std::vector<Keyframe> RobotNode::TakeKeyframes() { return broadcaster_.TakeKeyframes(); }

void RobotNode::GoHome(Time now, std::string why) {
  mission_.GoHome(now, std::move(why));
  path_.clear();
  PlanToGoal(now);
}

void RobotNode::GiveUpGoal(Time now, const std::string& why) {
  const GiveUpOutcome outcome = mission_.GiveUpGoal(now, why);
  if (outcome == GiveUpOutcome::kNoGoal) return;
  path_.clear();
  follower_.SetTrajectory({});
  if (outcome == GiveUpOutcome::kGoingHome) {
    path_.clear();
    PlanToGoal(now);
  }
}

void RobotNode::SelectFrontier(Time now) {
  mission_.MarkSelection(now);
  // Peers standing still are no obstacle for the choice (a robot in the start
  // block would find no frontier reachable): the plan to it waits for them.
  const Grid2D<uint8_t> merged = FleetView(now, /*standing_peers_block=*/false);
  if (merged.limits().num_cells() == 0) return;
  const int64_t known = std::count_if(merged.data().begin(), merged.data().end(),
                                      [](uint8_t v) { return v != kUnknownCell; });
  const double cell_area = merged.limits().resolution() * merged.limits().resolution();
  if (std::optional<std::string> why = mission_.ObserveMappedArea(known, cell_area, now)) {
    GoHome(now, std::move(*why));
    return;
  }
  // One footprint for frontiers and plans: a frontier passable for a smaller
  // radius than the planner inflates by is a goal no plan reaches (scale11:
  // 0.18 vs 0.20 m, 2M expansions spent on one such goal).
  exploration::ExplorationMapOptions map_options = options_.map;
  map_options.robot_radius = options_.planner.inflation_radius;
  const exploration::ExplorationMap map = exploration::BuildExplorationMap(merged, map_options);
  const MapLimits& limits = map.passable.limits();
  const int search = static_cast<int>(std::ceil(0.6 / limits.resolution()));

  std::vector<CellIndex> cells;
  const std::optional<CellIndex> own = exploration::NearestPassable(
      map.passable, limits.WorldToCell(slam_.pose().translation()), search);
  if (!own) {
    mission_.Note("own position is not passable in the merged map");
    return;
  }
  cells.push_back(*own);
  for (const PeerState& peer : peers_.Active(now)) {
    if (peer.mode != RobotMode::kExploring) continue;
    const std::optional<CellIndex> c = exploration::NearestPassable(
        map.passable, limits.WorldToCell(peer.pose.translation()), search);
    if (c) cells.push_back(*c);
  }

  Result<exploration::TargetChoice> choice = exploration::ChooseTarget(
      map, cells, 0, mission_.blacklist(), now, *allocator_, options_.targets);
  if (!choice.ok()) {
    if (std::optional<std::string> why = mission_.OnNoFrontier(now, choice.status().message())) {
      GoHome(now, std::move(*why));
    }
    return;
  }
  const Eigen::Vector2d target = limits.CellCenter(choice->assignment.target);
  if (mission_.OnFrontier(now, target, choice->assignment.rank, choice->frontiers_seen)) {
    path_.clear();
    PlanToGoal(now);
  }
}

bool RobotNode::PlanToGoal(Time now, const Grid2D<uint8_t>* view) {
  if (!mission_.goal()) return false;
  const Eigen::Vector2d goal_point = mission_.goal()->point;
  last_plan_ = now;
  ++plans_;
  std::optional<Grid2D<uint8_t>> built;
  const Grid2D<uint8_t>& merged = view != nullptr ? *view : built.emplace(FleetView(now));
  if (merged.limits().num_cells() == 0) return false;
  const double max_distance =
      std::max(options_.planner.penalty_distance, options_.planner.inflation_radius) +
      2.0 * merged.limits().resolution();
  const DistanceMap distances = DistanceMap::ComputeExact(
      KnownObstacles(merged, options_.map.occupied_percent), max_distance);
  planning::LatticePlanner planner(distances, options_.planner);

  // The coarse merged map thickens walls by up to a cell: a robot hugging a
  // wall or a goal beside one may fall inside the inflation. Plan from / to the
  // nearest clear point instead; the follower closes the gap.
  auto clear_point = [&](const Eigen::Vector2d& p) -> std::optional<Eigen::Vector2d> {
    if (planner.IsClear(p)) return p;
    const MapLimits& lattice = planner.passable().limits();
    const std::optional<CellIndex> c =
        exploration::NearestPassable(planner.passable(), lattice.WorldToCell(p),
                                     static_cast<int>(std::ceil(0.5 / lattice.resolution())));
    if (!c) return std::nullopt;
    return lattice.CellCenter(*c);
  };
  const std::optional<Eigen::Vector2d> start = clear_point(slam_.pose().translation());
  const std::optional<Eigen::Vector2d> goal = clear_point(goal_point);
  planning::PlanRequest request;
  request.start = Pose2(start.value_or(slam_.pose().translation()), slam_.pose().theta());
  // The speed the robot is commanded to keep (the estimate jitters by a few
  // cm/s at rest, and a plan from a moving start cannot turn in place).
  const double commanded = 0.5 * (last_command_.left + last_command_.right);
  request.start_speed = commanded >= 0.1 ? commanded : 0.0;
  request.goal = goal.value_or(goal_point);
  // Far goals go in stages (path_staging.h).
  planned_to_waypoint_ = false;
  const PathStage stage = StagePath(planner.passable(), request.start.translation(), request.goal);
  if (stage.no_path) {
    // The 2D way does not exist on the planner's grid: A* would only burn its
    // expansion budget (2M states, seconds of CPU on a whole floor) to say so.
    last_plan_failure_ = "no path on the planner's grid (2D wavefront)";
    return OnPlanFailed(now, merged, planner.passable(), request.start.translation(),
                        "planning failed: " + last_plan_failure_);
  }
  if (stage.waypoint) {
    request.goal = *stage.waypoint;
    planned_to_waypoint_ = true;
  }
  planning::PlanResult result = planner.Plan(request, planning::Heuristic::kWavefront);
  if (!result.ok() && request.start_speed > 0.0 &&
      result.outcome != planning::PlanOutcome::kGoalOccupied) {
    request.start_speed = 0.0;  // Brake and start again from rest.
    result = planner.Plan(request, planning::Heuristic::kWavefront);
  }
  if (!result.ok()) {
    last_plan_failure_ = result.message;
    return OnPlanFailed(now, merged, planner.passable(), request.start.translation(),
                        "planning failed: " + result.message);
  }
  path_ = result.trajectory;
  planned_goal_ = goal_point;
  // Progress along the way, not only in a straight line (path_staging.h): the
  // measured 2D path, or this plan's length when it goes to the goal in one.
  mission_.OnPathDistance(now, stage.path_distance.value_or(
                                   planned_to_waypoint_ ? std::numeric_limits<double>::infinity()
                                                        : planning::PathLength(result.trajectory)));
  follower_.SetTrajectory(result.trajectory);
  return true;
}

void RobotNode::RebaseTime(Duration shift) {
  if (last_plan_ != Time()) last_plan_ += shift;
  mission_.RebaseTime(shift);
  recovery_.RebaseTime(shift);
  peers_.RebaseTime(shift);
  broadcaster_.RebaseTime(shift);
}

control::TrackCommand RobotNode::Tick(Time now) {
  last_command_ = Step(now);
  return last_command_;
}

control::TrackCommand RobotNode::Step(Time now) {
  bool restarted = false;
  if (ticked_ && now < last_tick_ - std::chrono::seconds(1)) {
    // The clock restarted (a simulator restart): keep map and mission, move
    // every deadline to the new time base.
    RebaseTime(now - last_tick_);
    last_tick_ = now;
    restarted = true;
  }
  // The first tick, and the first after a restart, count one nominal period.
  const double dt =
      ticked_ && !restarted ? std::clamp(ToSeconds(now) - ToSeconds(last_tick_), 0.0, 0.5) : 0.05;
  ticked_ = true;
  last_tick_ = now;
  // The same instant again (or a clock a little behind): nothing new to do.
  if (dt <= 0.0) return last_command_;
  if (!mission_.on_mission() || mission_.Waiting(now)) return Stop();
  // Issue 14 §3: calibrate the Kinect at the mission's start, turning in
  // place, before exploring (a no-op with RGB-D off).
  if (calibration_.status() == CalibrationState::kNone)
    calibration_.Start(now, slam_.pose().theta());
  if (calibration_.status() == CalibrationState::kRunning) {
    const double rate = calibration_.Step(now, slam_.pose().theta());
    const double half = 0.5 * rate * options_.follower.track_separation;
    return control::TrackCommand{
        -half, half,
        rate == 0.0 ? control::FollowerState::kIdle : control::FollowerState::kTurningInPlace};
  }
  // Lost: stand still while the relocaliser searches (a robot that does not
  // know where it is cannot follow a plan), then plan afresh.
  if (monitor_.lost()) return Stop();
  // Waiting for peers that stand in the way (OnPlanFailed), then plan again.
  if (mission_.Held(now)) return Stop();
  const Eigen::Vector2d position = slam_.pose().translation();
  if (mission_.mode() == RobotMode::kExploring) {
    if (std::optional<std::string> why = mission_.ReasonToGoHome(now, position, state_of_charge_)) {
      GoHome(now, std::move(*why));
    } else if (mission_.SelectionDue(now)) {
      SelectFrontier(now);
    }
  }
  if (!mission_.on_mission()) return Stop();
  if (!mission_.goal()) {
    if (mission_.mode() == RobotMode::kReturning) GoHome(now, mission_.detail());
    if (!mission_.goal()) return Stop();
  }
  switch (mission_.TrackGoal(now, position)) {
    case GoalProgress::kOperatorGoalReached:  // Exploring again from the next step.
      ReportGoal(now);
      path_.clear();
      return Stop();
    case GoalProgress::kHome:
      path_.clear();
      return Stop();
    case GoalProgress::kNoProgress:
      if (ParkBesideWalledInStart(now)) return Stop();
      GiveUpGoal(now, "no progress towards the goal");
      return Stop();
    case GoalProgress::kOnTheWay:
      break;
  }
  // Issue 17 §4: meeting a lower-id robot head-on, stop and let it plan
  // around this one (it does once this one has stood still).
  if (const std::optional<int> peer = YieldTo(now)) {
    if (mission_.Hold(now, 1.0, "giving way to robot " + std::to_string(*peer))) {
      path_.clear();
      return Stop();
    }
  }
  std::optional<Grid2D<uint8_t>> view;  // Built once for the path check and the plan.
  if (path_.empty() || (ToSeconds(now) - ToSeconds(last_plan_) >= options_.mission.replan_period &&
                        !KeepPath(now, &view))) {
    if (!PlanToGoal(now, view ? &*view : nullptr)) return Stop();
  }
  control::TrackCommand command =
      follower_.Update(slam_.pose(), dt, &slam_.distance_map(), front_range_);
  follower_state_ = command.state;
  const RecoveryStep recovery = recovery_.Update(now, slam_.pose(), command, slam_.distance_map());
  if (recovery.replan) path_.clear();  // Re-plan from where the robot ended up.
  if (recovery.command) return *recovery.command;
  if (command.state == control::FollowerState::kArrived && planned_to_waypoint_) {
    path_.clear();  // At a waypoint: plan the next stage.
    return Stop();
  }
  if (command.state == control::FollowerState::kArrived) {
    // The lattice end point of a way home may sit short of the start: plan the rest.
    if (mission_.goal()->operator_goal) {
      mission_.OnOperatorGoalReached(now, position);
      ReportGoal(now);
    } else if (!mission_.goal()->home) {
      mission_.OnFrontierReached(now, position);
    }
    path_.clear();
    return Stop();
  }
  return command;
}

RobotStatus RobotNode::status() const {
  RobotStatus s;
  s.robot = robot_;
  s.stamp = std::max(last_tick_, last_pose_stamp_);
  s.pose = slam_.pose();
  const std::optional<Eigen::Vector2d> wheels = odometry_.Speeds(last_pose_stamp_);
  s.linear_velocity = wheels ? wheels->x() : linear_velocity_;
  s.angular_velocity = wheels ? wheels->y() : angular_velocity_;
  s.state_of_charge = state_of_charge_;
  s.mode = mission_.mode();
  if (mission_.goal()) s.target = mission_.goal()->point;
  s.path.reserve(path_.size());
  for (const planning::TrajectoryPoint& p : path_) s.path.push_back(p.pose.translation());
  s.distance = distance_;
  s.frontiers = mission_.frontiers_seen();
  s.detail = mission_.detail();
  if (mission_.Held(last_tick_)) s.detail += "; " + mission_.hold_note();
  if (!goal_report_.empty() && last_tick_ <= goal_report_until_) s.detail = goal_report_;
  s.localisation = monitor_.state();
  s.localisation_quality = monitor_.assessment().quality;
  s.calibration = calibration_.status();
  s.calibration_residual = calibration_.residual();
  return s;
}

NodeDiagnostics RobotNode::diagnostics() const {
  NodeDiagnostics d;
  d.goals_reached = mission_.goals_reached();
  d.goals_failed = mission_.goals_failed();
  d.recoveries = recovery_.recoveries();
  d.plans = plans_;
  d.paths_kept = paths_kept_;
  d.beams_on_peers = beams_on_peers_;
  d.follower = follower_state_;
  d.losses = monitor_.losses();
  d.relocalisations = relocalisations_;
  d.relocalisation_searches = relocaliser_.searches();
  d.time_lost = time_lost_;
  d.scans_not_inserted = scans_not_inserted_;
  return d;
}

}  // namespace cartomatic::node
