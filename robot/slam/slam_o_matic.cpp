#include "robot/slam/slam_o_matic.h"

#include <algorithm>
#include <cmath>

#include "robot/slam/weak_direction.h"

namespace cartomatic::slam {

SlamOMatic::SlamOMatic(const SlamOptions& options, const Pose2& start)
    : options_(options),
      grid_(OccupancyGrid::Covering(
          options.resolution, start.translation().array() - options.insertion.grow_margin,
          start.translation().array() + options.insertion.grow_margin, options.occupancy)),
      distance_(grid_.limits(), options.distance_radius),
      pose_(start),
      previous_pose_(start),
      last_keyframe_pose_(start) {}

std::vector<Eigen::Vector2f> SlamOMatic::ScanPoints(const LaserScan& scan) const {
  std::vector<Eigen::Vector2f> points;
  points.reserve(scan.ranges.size());
  const double spacing2 = options_.min_point_spacing * options_.min_point_spacing;
  Eigen::Vector2d last(1e9, 1e9);
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    if (!scan.IsReturn(k) || scan.ranges[k] > options_.insertion.max_insert_range ||
        scan.ranges[k] > options_.max_match_range) {
      continue;
    }
    const double a = scan.BeamAngle(k);
    const Eigen::Vector2d p =
        options_.sensor_in_robot *
        Eigen::Vector2d(scan.ranges[k] * std::cos(a), scan.ranges[k] * std::sin(a));
    if ((p - last).squaredNorm() < spacing2) continue;
    last = p;
    points.push_back(p.cast<float>());
  }
  return points;
}

Pose2 SlamOMatic::Predict(Time stamp, const std::optional<Pose2>& odometry,
                          bool* from_odometry) const {
  *from_odometry = false;
  const double dt = ToSeconds(stamp - stamp_);
  if (odometry && odometry_) {
    // The odometry increment since the last scan, applied to the estimate,
    // unless it is faster than the robot can move (encoder glitches: the
    // CSAIL log's odometry jumps by 50° in one scan); then constant velocity.
    const Pose2 step = Between(*odometry_, *odometry);
    const double span = std::max(dt, 1e-3);
    if (step.translation().norm() <= options_.max_odometry_speed * span &&
        std::abs(step.theta()) <= options_.max_odometry_turn_rate * span) {
      *from_odometry = true;
      return pose_ * step;
    }
  }
  if (scans_ < 2) return pose_;
  // Constant velocity: repeat the last motion, scaled to this scan's interval.
  const double dt_prev = ToSeconds(stamp_ - previous_stamp_);
  if (!(dt_prev > 1e-6) || !(dt > 0.0)) return pose_;
  const double ratio = std::min(dt / dt_prev, 3.0);
  const Pose2 delta = Between(previous_pose_, pose_);
  return pose_ * Pose2(delta.translation() * ratio, delta.theta() * ratio);
}

SlamUpdate SlamOMatic::AddScan(const LaserScan& scan, const std::optional<Pose2>& odometry) {
  SlamUpdate update;
  update.predicted = Predict(scan.stamp, odometry, &update.odometry);
  if (scans_ == 0) {
    update.pose = pose_;
  } else {
    const std::vector<Eigen::Vector2f> points = ScanPoints(scan);
    update.match = mapping::MatchScan(distance_, points, update.predicted, options_.matcher);
    const double dt = ToSeconds(scan.stamp - stamp_);
    update.recovery.unreliable_prediction =
        !update.odometry && !(dt > 0.0 && dt <= options_.recovery.max_prediction_gap);
    if (options_.recovery.enabled && !points.empty()) Recover(points, dt, &update);
    update.pose = update.match.pose;
    if (update.match.low_confidence && update.odometry && options_.hold_weak_axis &&
        !points.empty()) {
      const mapping::ScanMatcherOptions& m = options_.matcher;
      const TranslationCurvature c = MeasureTranslationCurvature(
          distance_, points, update.match.pose, m.truncation, m.probe_step);
      // Curvature k gives the matcher's slope k * step / 2 (m of cost per m).
      const double strong_slope = c.strong * m.probe_step / 2;
      update.pose = strong_slope < m.min_translation_slope
                        ? Pose2(update.predicted.translation(), update.match.pose.theta())
                        : HoldPredictionAlongWeakAxis(update.match.pose, update.predicted, c);
    }
  }
  previous_pose_ = pose_;
  previous_stamp_ = stamp_;
  pose_ = update.pose;
  stamp_ = scan.stamp;
  if (odometry) odometry_ = odometry;

  const Pose2 moved = Between(last_keyframe_pose_, pose_);
  const bool keyframe = scans_ == 0 || moved.translation().norm() >= options_.keyframe_distance ||
                        std::abs(moved.theta()) >= options_.keyframe_angle ||
                        ToSeconds(scan.stamp - last_keyframe_stamp_) >= options_.keyframe_interval;
  if (keyframe) {
    Insert(scan, pose_);
    last_keyframe_pose_ = pose_;
    last_keyframe_stamp_ = scan.stamp;
    ++keyframes_;
    update.inserted = true;
  }
  ++scans_;
  return update;
}

mapping::SearchField SlamOMatic::Field(const Pose2& center, double linear_window) const {
  const double reach =
      std::min(options_.recovery.search.max_point_range, options_.max_match_range) + linear_window +
      2 * options_.resolution;
  return mapping::SearchField::FromDistanceMap(distance_, options_.recovery.field,
                                               center.translation().array() - reach,
                                               center.translation().array() + reach, &grid_);
}

void SlamOMatic::Recover(std::span<const Eigen::Vector2f> points, double dt, SlamUpdate* update) {
  const RecoveryOptions& r = options_.recovery;
  RecoveryInfo& info = update->recovery;
  const bool poor = update->match.score > r.trigger_score ||
                    (r.on_low_confidence && update->match.low_confidence);
  if (!info.unreliable_prediction && !poor) return;
  // The window grows with the time the robot had to move; a gap that is not
  // a positive time (clock jump) gets the widest.
  const double span = dt > 0.0 ? dt : 1e9;
  info.linear_window = std::clamp(r.min_linear_window + span * r.max_speed, r.min_linear_window,
                                  r.max_linear_window);
  info.angular_window = std::clamp(r.min_angular_window + span * r.max_turn_rate,
                                   r.min_angular_window, r.max_angular_window);
  mapping::CorrelativeSearchOptions search = r.search;
  search.linear_window = info.linear_window;
  search.angular_window = info.angular_window;
  const Pose2 center = info.unreliable_prediction ? pose_ : update->predicted;
  const mapping::SearchField field = Field(center, info.linear_window);
  const mapping::CorrelativeMatch found = mapping::SearchPose(field, points, center, search);
  info.searched = true;
  info.found = found.found;
  info.scored = found.scored;
  info.lattice = found.lattice;
  info.local_field_score = mapping::ScorePose(field, points, update->match.pose);
  info.field_score = info.local_field_score;
  if (!found.found) return;
  info.search_score = found.score;
  mapping::ScanMatcherOptions refine = options_.matcher;
  refine.heading_seeds = 0;  // The search already chose the basin.
  mapping::ScanMatchResult m = mapping::MatchScan(distance_, points, found.pose, refine);
  const double score = mapping::ScorePose(field, points, m.pose);
  m.iterations += update->match.iterations;
  m.evaluations += update->match.evaluations;
  update->match.iterations = m.iterations;
  update->match.evaluations = m.evaluations;
  // The window holds every pose the robot can have reached: a local match
  // outside it (Nelder–Mead from a wrong prediction slid away) is not one.
  const Pose2 local_step = Between(center, update->match.pose);
  const bool local_plausible =
      std::abs(local_step.x()) <= info.linear_window &&
      std::abs(local_step.y()) <= info.linear_window &&
      std::abs(NormalizeAngle(update->match.pose.theta() - center.theta())) <= info.angular_window;
  if (!local_plausible || score > info.local_field_score + r.min_field_gain) {
    update->match = m;
    info.used = true;
    info.field_score = score;
  }
}

void SlamOMatic::Insert(const LaserScan& scan, const Pose2& pose) {
  mapping::ObstacleChanges changes;
  const bool grew = mapping::InsertScan(pose * options_.sensor_in_robot, scan, options_.insertion,
                                        &grid_, &changes);
  // Growth re-lays the distance map over the new limits.
  if (grew) distance_.Regrid(grid_.limits());
  // A cell can flip more than once within a scan: follow its final state.
  // Removals first, so that their local recompute sees only old obstacles.
  for (const CellIndex& c : changes.stopped_being_obstacle) {
    if (!grid_.IsObstacle(c)) distance_.RemoveObstacle(c);
  }
  for (const CellIndex& c : changes.became_obstacle) {
    if (grid_.IsObstacle(c)) distance_.AddObstacle(c);
  }
}

void SlamOMatic::RebuildMap(std::span<const MapScan> scans, const Pose2& correction) {
  pose_ = correction * pose_;
  previous_pose_ = correction * previous_pose_;
  last_keyframe_pose_ = correction * last_keyframe_pose_;
  const Eigen::Vector2d c = pose_.translation();
  grid_ = OccupancyGrid::Covering(options_.resolution, c.array() - options_.insertion.grow_margin,
                                  c.array() + options_.insertion.grow_margin, options_.occupancy);
  distance_ = DistanceMap(grid_.limits(), options_.distance_radius);
  for (const MapScan& s : scans) Insert(*s.scan, s.pose);
}

}  // namespace cartomatic::slam
