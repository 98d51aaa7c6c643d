#include "robot/mission/mission_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "robot/evaluation/coverage.h"

namespace cartomatic::mission {

namespace {

// Inserts keeping stamp order; samples usually arrive in order (push_back).
void InsertByStamp(std::vector<StampedPose2>* poses, const StampedPose2& p) {
  if (poses->empty() || poses->back().stamp < p.stamp) {
    poses->push_back(p);
    return;
  }
  auto it = std::lower_bound(poses->begin(), poses->end(), p.stamp,
                             [](const StampedPose2& a, Time t) { return a.stamp < t; });
  if (it != poses->end() && it->stamp == p.stamp) return;  // Redelivered.
  poses->insert(it, p);
}

// The truth at `t` interpolated between its neighbours, if they are close enough.
std::optional<Pose2> TruthAt(const std::vector<StampedPose2>& truth, Time t, Duration max_gap) {
  auto hi = std::lower_bound(truth.begin(), truth.end(), t,
                             [](const StampedPose2& a, Time s) { return a.stamp < s; });
  if (hi != truth.end() && hi->stamp == t) return hi->pose;
  if (hi == truth.begin() || hi == truth.end()) return std::nullopt;
  const StampedPose2& b = *hi;
  const StampedPose2& a = *(hi - 1);
  if (b.stamp - a.stamp > max_gap) return std::nullopt;
  const double u = ToSeconds(t - a.stamp) / ToSeconds(b.stamp - a.stamp);
  const Eigen::Vector2d xy = (1.0 - u) * a.pose.translation() + u * b.pose.translation();
  const double dtheta = NormalizeAngle(b.pose.theta() - a.pose.theta());
  return Pose2(xy, a.pose.theta() + u * dtheta);
}

}  // namespace

MissionMonitor::MissionMonitor(Grid2D<uint8_t> reachable, const MissionMonitorOptions& options)
    : options_(options), reachable_(std::move(reachable)) {
  CARTO_CHECK(options_.robots >= 1);
  CARTO_CHECK(options_.coverage_period > Duration::zero());
  robots_.resize(options_.robots);
  for (int r = 0; r < options_.robots; ++r) robots_[r].robot = r;
}

MissionMonitor::~MissionMonitor() = default;

void MissionMonitor::OnClock(Time now) {
  if (now > now_) now_ = now;
  for (RobotRecord& r : robots_) {
    if (!r.lost && r.silent_since && now_ - *r.silent_since >= options_.silent_grace) {
      char for_s[48];
      std::snprintf(for_s, sizeof for_s, " for %.1f s (simulated)",
                    ToSeconds(now_ - *r.silent_since));
      r.lost = true;
      r.lost_silent = true;
      r.lost_reason = r.silent_reason + for_s;
    }
  }
  if (start_ && now_ >= next_coverage_ + options_.tile_delay) {
    // Issue 17 §3: the sample at next_coverage_, of the tiles stamped by then.
    (void)ApplyHeldTiles(next_coverage_);  // A refused tile was refused on arrival too.
    sample_at_ = next_coverage_;
    SampleCoverage();
    sample_at_.reset();
    // Catch up without piling samples after a long gap.
    while (next_coverage_ + options_.tile_delay <= now_) {
      next_coverage_ += options_.coverage_period;
    }
  }
}

Status MissionMonitor::ApplyHeldTiles(std::optional<Time> until) {
  Status first;
  std::vector<std::pair<int, MapTile>> later;
  for (auto& [robot, tile] : held_tiles_) {
    if (until && tile.stamp > *until) {
      later.emplace_back(robot, std::move(tile));
      continue;
    }
    if (!fleet_map_) fleet_map_ = std::make_unique<node::FleetMap>(-1, tile.resolution);
    if (Status s = fleet_map_->Update(robot, tile); !s.ok() && first.ok()) first = s;
    tiles_changed_ = true;
  }
  held_tiles_ = std::move(later);
  return first;
}

Status MissionMonitor::OnRobotReport(const RobotReport& report) {
  if (!ValidRobot(report.robot)) {
    return InvalidArgumentError("RobotState of unknown robot " + std::to_string(report.robot) +
                                " (fleet of " + std::to_string(options_.robots) + ")");
  }
  RobotRecord& r = robots_[report.robot];
  if (r.seen && report.stamp < r.last_report) return Status::Ok();  // Stale.
  if (r.seen && r.localisation == LocalisationState::kLost) {
    r.time_lost_s += ToSeconds(report.stamp - r.last_report);
  }
  const bool on_mission = start_ && report.stamp >= *start_;
  if (on_mission && r.seen && r.localisation == LocalisationState::kDegraded) {
    r.time_degraded_s += ToSeconds(report.stamp - r.last_report);
  }
  if (on_mission) r.worst_quality = std::min(r.worst_quality, report.localisation_quality);
  if (report.localisation == LocalisationState::kLost &&
      (!r.seen || r.localisation != LocalisationState::kLost)) {
    ++r.losses;
    if (!r.first_lost_at) r.first_lost_at = report.stamp;
  }
  r.silent_since.reset();  // It writes again.
  if (r.lost && r.lost_silent) {
    // Lost for its silence only: it was alive (a lapsed wall-clock lease).
    r.lost = false;
    r.lost_silent = false;
    ++r.returns;
    r.lost_reason = "taken back after: " + r.lost_reason;
  }
  r.localisation = report.localisation;
  r.calibration = report.calibration;
  r.calibration_residual = report.calibration_residual;
  r.seen = true;
  r.last_report = report.stamp;
  r.mode = report.mode;
  r.detail = report.detail;
  r.distance_estimated = report.distance;
  r.keyframes_recorded = report.keyframes_recorded;
  if (IsFinal(report.mode) && !r.final_at) r.final_at = report.stamp;
  if (report.mode == RobotMode::kAborted && !r.aborted_at) r.aborted_at = report.stamp;
  if (start_ && report.stamp >= *start_) InsertByStamp(&r.estimated, {report.stamp, report.pose});
  if (report.stamp > now_) now_ = report.stamp;
  return Status::Ok();
}

Status MissionMonitor::OnMapTile(int robot, const MapTile& tile) {
  if (!ValidRobot(robot)) {
    return InvalidArgumentError("MapTile of unknown robot " + std::to_string(robot));
  }
  if (tile.level != options_.tile_level) return Status::Ok();
  if (tile.stamp != Time() && start_) {  // Issue 17 §3: counted at its stamp.
    held_tiles_.emplace_back(robot, tile);
    return Status::Ok();
  }
  if (!fleet_map_) fleet_map_ = std::make_unique<node::FleetMap>(-1, tile.resolution);
  CARTO_RETURN_IF_ERROR(fleet_map_->Update(robot, tile));
  tiles_changed_ = true;
  return Status::Ok();
}

Status MissionMonitor::OnGroundTruth(int robot, const StampedPose2& pose) {
  if (!ValidRobot(robot)) {
    return InvalidArgumentError("GroundTruthPose of unknown robot " + std::to_string(robot));
  }
  RobotRecord& r = robots_[robot];
  const bool appended = r.truth.empty() || r.truth.back().stamp < pose.stamp;
  if (appended && !r.truth.empty()) {
    r.distance_truth += (pose.pose.translation() - r.truth.back().pose.translation()).norm();
  }
  InsertByStamp(&r.truth, pose);
  if (pose.stamp > now_) now_ = pose.stamp;
  return Status::Ok();
}

void MissionMonitor::OnRobotLost(int robot, std::string reason) {
  if (!ValidRobot(robot)) return;
  RobotRecord& r = robots_[robot];
  if (r.lost && !r.lost_silent) return;
  r.lost = true;
  r.lost_silent = false;  // Gone for good: no report takes it back.
  r.lost_reason = std::move(reason);
}

void MissionMonitor::OnRobotSilent(int robot, std::string reason) {
  if (!ValidRobot(robot)) return;
  RobotRecord& r = robots_[robot];
  if (r.lost || r.silent_since) return;
  r.silent_since = now_;
  r.silent_reason = std::move(reason);
  ++r.silences;
}

void MissionMonitor::Start(Time now) {
  if (start_) return;
  if (now > now_) now_ = now;
  start_ = now;
  next_coverage_ = now;
  OnClock(now);
}

void MissionMonitor::MarkAborted(Time now) {
  if (!abort_) abort_ = now;
}

void MissionMonitor::Finish() {
  if (!start_) return;
  (void)ApplyHeldTiles(std::nullopt);  // Issue 17 §3: the end counts every tile.
  if (!coverage_.empty() && coverage_.back().time_s >= elapsed_s()) return;
  tiles_changed_ = true;
  SampleCoverage();
}

double MissionMonitor::elapsed_s() const { return start_ ? ToSeconds(now_ - *start_) : 0.0; }

int MissionMonitor::robots_seen() const {
  return static_cast<int>(
      std::count_if(robots_.begin(), robots_.end(), [](const RobotRecord& r) { return r.seen; }));
}

bool MissionMonitor::AllIn(RobotMode mode) const {
  return std::all_of(robots_.begin(), robots_.end(),
                     [&](const RobotRecord& r) { return r.seen && r.mode == mode; });
}

bool MissionMonitor::AllFinished() const {
  return std::all_of(robots_.begin(), robots_.end(),
                     [](const RobotRecord& r) { return r.lost || (r.seen && IsFinal(r.mode)); });
}

std::optional<MissionEnd> MissionMonitor::Done() const {
  if (!start_) return std::nullopt;
  if (AllFinished()) return MissionEnd::kAllFinished;
  if (options_.time_limit > Duration::zero() && now_ - *start_ >= options_.time_limit) {
    return MissionEnd::kTimeLimit;
  }
  return std::nullopt;
}

Time MissionMonitor::SettleTime() const {
  if (options_.tile_delay <= Duration::zero()) return Time();
  std::optional<Time> last;
  for (const RobotRecord& r : robots_) {
    if (r.final_at && (!last || *r.final_at > *last)) last = r.final_at;
  }
  return last ? *last + options_.tile_delay : Time();
}

const RobotRecord& MissionMonitor::robot(int id) const {
  CARTO_CHECK(ValidRobot(id));
  return robots_[id];
}

Grid2D<uint8_t> MissionMonitor::MergedMap() const {
  return fleet_map_ ? fleet_map_->Merge() : Grid2D<uint8_t>();
}

double MissionMonitor::CoverageWithout(const std::vector<int>& excluded) const {
  if (!fleet_map_) return 0.0;
  node::FleetMap kept(-1, fleet_map_->resolution());
  bool any = false;
  for (int robot : fleet_map_->Robots()) {
    if (std::find(excluded.begin(), excluded.end(), robot) != excluded.end()) continue;
    for (const MapTile& tile : fleet_map_->Tiles(robot)) {
      CARTO_CHECK(kept.Update(robot, tile).ok());
      any = true;
    }
  }
  return any ? evaluation::CountCoverage(reachable_, kept.Merge()).fraction() : 0.0;
}

std::vector<int> MissionMonitor::LostRobots() const {
  std::vector<int> lost;
  for (const RobotRecord& r : robots_) {
    if (r.localisation == LocalisationState::kLost) lost.push_back(r.robot);
  }
  return lost;
}

double MissionMonitor::TrustedCoverage() const {
  const std::vector<int> lost = LostRobots();
  return lost.empty() ? last_coverage() : CoverageWithout(lost);
}

void MissionMonitor::SampleCoverage() {
  CoverageSample s;
  s.time_s = sample_at_ && start_ ? ToSeconds(*sample_at_ - *start_) : elapsed_s();
  if (!tiles_changed_ && !coverage_.empty()) {
    s.fraction = coverage_.back().fraction;
    s.known_cells = coverage_.back().known_cells;
  } else if (fleet_map_) {
    const evaluation::CoverageCount count =
        evaluation::CountCoverage(reachable_, fleet_map_->Merge());
    s.fraction = count.fraction();
    s.known_cells = count.known;
  }
  tiles_changed_ = false;
  coverage_.push_back(s);
}

std::optional<double> MissionMonitor::TimeToCoverage(double fraction) const {
  for (const CoverageSample& s : coverage_) {
    if (s.fraction >= fraction) return s.time_s;
  }
  return std::nullopt;
}

std::vector<TrajectoryPair> MissionMonitor::PairedTrajectory(int robot) const {
  const RobotRecord& r = this->robot(robot);
  std::vector<TrajectoryPair> pairs;
  pairs.reserve(r.estimated.size());
  for (const StampedPose2& e : r.estimated) {
    std::optional<Pose2> truth = TruthAt(r.truth, e.stamp, options_.max_truth_gap);
    if (truth) pairs.push_back({e.stamp, e.pose, *truth});
  }
  return pairs;
}

TrajectoryError MissionMonitor::TrajectoryErrorOf(int robot) const {
  TrajectoryError error;
  double sum_sq = 0.0;
  for (const TrajectoryPair& p : PairedTrajectory(robot)) {
    const double d = (p.estimated.translation() - p.truth.translation()).norm();
    sum_sq += d * d;
    error.max = std::max(error.max, d);
    ++error.pairs;
  }
  if (error.pairs > 0) error.rmse = std::sqrt(sum_sq / error.pairs);
  return error;
}

double MissionMonitor::MovementAfter(int robot, Time since) const {
  const RobotRecord& r = this->robot(robot);
  auto it = std::lower_bound(r.truth.begin(), r.truth.end(), since,
                             [](const StampedPose2& a, Time t) { return a.stamp < t; });
  if (it == r.truth.end()) return 0.0;
  const Eigen::Vector2d from = it->pose.translation();
  double moved = 0.0;
  for (; it != r.truth.end(); ++it) {
    moved = std::max(moved, (it->pose.translation() - from).norm());
  }
  return moved;
}

}  // namespace cartomatic::mission
