#include "robot/slam/slam_o_matic.h"

#include <algorithm>
#include <cmath>

#include "robot/slam/weak_direction.h"
#include "shared/mapping/scan_points.h"

namespace cartomatic::slam {

SlamOMatic::SlamOMatic(const SlamOptions& options, const Pose2& start)
    : options_(options),
      grid_(OccupancyGrid::Covering(
          options.resolution, start.translation().array() - options.insertion.grow_margin,
          start.translation().array() + options.insertion.grow_margin, options.occupancy)),
      distance_(grid_.limits(), options.distance_radius),
      pose_(start),
      previous_pose_(start),
      last_keyframe_pose_(start) {
  if (options_.sub_cell_points) {
    distance_.EnableSubCellPoints();
    hit_sums_ = Grid2D<CellHits>(grid_.limits(), CellHits{});
  }
}

std::vector<Eigen::Vector2f> SlamOMatic::ScanPoints(const LaserScan& scan) const {
  return ScanPoints(scan, options_.max_match_range);
}

std::vector<Eigen::Vector2f> SlamOMatic::ScanPoints(const LaserScan& scan, double max_range) const {
  return mapping::ScanEndPoints(scan, options_.sensor_in_robot,
                                std::min(options_.insertion.max_insert_range, max_range),
                                options_.min_point_spacing);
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
  const Pose2 last_step = Between(previous_pose_, pose_);
  // A long gap (or a clock jump): no velocity to trust. The scans of such logs
  // are keyframes taken after a set travel or turn (Intel: 1 m or 30°), and
  // the last step repeated is the better guess (Intel: 0.11 m / 5.5° off at
  // the median, against 0.67 m / 22° for the last pose and 0.18 m / 15° for
  // the velocity times the gap).
  if (!(dt > 0.0 && dt <= options_.recovery.max_prediction_gap)) return pose_ * last_step;
  // Constant velocity: repeat the last motion, scaled to this scan's interval.
  const double dt_prev = ToSeconds(stamp_ - previous_stamp_);
  if (!(dt_prev > 1e-6)) return pose_;
  const double ratio = std::min(dt / dt_prev, 3.0);
  return pose_ * Pose2(last_step.translation() * ratio, last_step.theta() * ratio);
}

SlamUpdate SlamOMatic::AddScan(const LaserScan& scan, const std::optional<Pose2>& odometry) {
  SlamUpdate update;
  update.predicted = Predict(scan.stamp, odometry, &update.odometry);
  if (scans_ == 0) {
    update.pose = pose_;
    update.match_range = options_.max_match_range;
  } else {
    const double dt = ToSeconds(scan.stamp - stamp_);
    update.recovery.unreliable_prediction =
        !update.odometry && !(dt > 0.0 && dt <= options_.recovery.max_prediction_gap);
    // Without a reliable prediction the far returns are matched too: they see
    // the ends of corridors whose near walls are the same all along (Intel:
    // 1 m pairs 0.13 -> 0.06 m with 30 m instead of 15 m). With one, the
    // nearer points suffice and far ones carry the heading error (docs/slam.md).
    const bool far = options_.recovery.enabled && update.recovery.unreliable_prediction &&
                     options_.recovery.search.max_point_range > options_.max_match_range;
    update.match_range = far ? options_.recovery.search.max_point_range : options_.max_match_range;
    std::vector<Eigen::Vector2f> points = ScanPoints(scan, update.match_range);
    const auto spread_points = [&] {
      if (options_.min_point_spacing >= options_.open_space_spacing) return points.size();
      return mapping::ScanEndPoints(
                 scan, options_.sensor_in_robot,
                 std::min(options_.insertion.max_insert_range, update.match_range),
                 options_.open_space_spacing)
          .size();
    };
    if (!far && update.odometry && options_.open_space_points > 0 &&
        static_cast<int>(spread_points()) < options_.open_space_points &&
        options_.insertion.max_insert_range > update.match_range) {
      update.match_range = options_.insertion.max_insert_range;
      points = ScanPoints(scan, update.match_range);
      update.open_space = true;
    }
    update.match = mapping::MatchScan(distance_, points, update.predicted, options_.matcher);
    if (options_.recovery.enabled && !points.empty()) {
      const std::vector<Eigen::Vector2f> search_points =
          !far && options_.recovery.search.max_point_range > options_.max_match_range
              ? ScanPoints(scan, options_.recovery.search.max_point_range)
              : points;
      Recover(points, search_points, dt, &update);
    }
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
  if (keyframe && insertions_) {
    Insert(scan, pose_);
    last_keyframe_pose_ = pose_;
    last_keyframe_stamp_ = scan.stamp;
    ++keyframes_;
    update.inserted = true;
  }
  ++scans_;
  return update;
}

mapping::SearchField SlamOMatic::Field(const Pose2& center, double points_reach,
                                       double linear_window) const {
  const double reach = points_reach + linear_window + 2 * options_.resolution;
  return mapping::SearchField::FromDistanceMap(distance_, options_.recovery.field,
                                               center.translation().array() - reach,
                                               center.translation().array() + reach, &grid_);
}

void SlamOMatic::Recover(std::span<const Eigen::Vector2f> points,
                         std::span<const Eigen::Vector2f> search_points, double dt,
                         SlamUpdate* update) {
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
  // The window is centred where the robot surely was (the last pose) when the
  // prediction is unreliable; the prior is the prediction either way.
  const Pose2 center = info.unreliable_prediction ? pose_ : update->predicted;
  const mapping::SearchPrior prior{.pose = update->predicted,
                                   .translation_weight = r.prior_translation_weight,
                                   .rotation_weight = r.prior_rotation_weight};
  if (prior.translation_weight > 0.0 || prior.rotation_weight > 0.0) search.prior = prior;
  search.angular_step_range = r.angular_step_range;
  double points_reach = 0.0;
  for (const Eigen::Vector2f& p : search_points) {
    points_reach = std::max(points_reach, static_cast<double>(p.norm()));
  }
  points_reach = std::min(points_reach, search.max_point_range);
  const mapping::SearchField field = Field(center, points_reach, info.linear_window);
  const mapping::CorrelativeMatch found = mapping::SearchPose(field, search_points, center, search);
  auto penalty = [&](const Pose2& pose) {
    return r.prior_translation_weight * (pose.translation() - prior.pose.translation()).norm() +
           r.prior_rotation_weight * std::abs(NormalizeAngle(pose.theta() - prior.pose.theta()));
  };
  info.searched = true;
  info.found = found.found;
  info.scored = found.scored;
  info.lattice = found.lattice;
  info.local_field_score = mapping::ScorePose(field, search_points, update->match.pose);
  info.field_score = info.local_field_score;
  if (!found.found) return;
  info.search_score = found.score;
  mapping::ScanMatcherOptions refine = options_.matcher;
  refine.heading_seeds = 0;  // The search already chose the basin.
  mapping::ScanMatchResult m = mapping::MatchScan(distance_, points, found.pose, refine);
  const double score = mapping::ScorePose(field, search_points, m.pose);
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
  const double gain =
      (score - penalty(m.pose)) - (info.local_field_score - penalty(update->match.pose));
  if (!local_plausible || gain > r.min_field_gain) {
    update->match = m;
    info.used = true;
    info.field_score = score;
  }
}

void SlamOMatic::Relocalise(const Pose2& pose, Time stamp, const std::optional<Pose2>& odometry) {
  pose_ = pose;
  previous_pose_ = pose;
  stamp_ = stamp;
  previous_stamp_ = stamp;
  odometry_ = odometry;
  last_keyframe_pose_ = pose;
  last_keyframe_stamp_ = stamp;
}

void SlamOMatic::Insert(const LaserScan& scan, const Pose2& pose) {
  mapping::ObstacleChanges changes;
  // The rays once: the sub-cell sums below read the same hits.
  const mapping::ScanRays rays =
      mapping::ComputeScanRays(pose * options_.sensor_in_robot, scan, options_.insertion);
  const bool grew = mapping::InsertScanRays(rays, options_.insertion, &grid_, &changes);
  // Growth re-lays the distance map over the new limits.
  if (grew) distance_.Regrid(grid_.limits());
  if (!options_.sub_cell_points) {
    // A cell can flip more than once within a scan: follow its final state.
    // Removals first, so that their local recompute sees only old obstacles.
    for (const CellIndex& c : changes.stopped_being_obstacle) {
      if (!grid_.IsObstacle(c)) distance_.RemoveObstacle(c);
    }
    for (const CellIndex& c : changes.became_obstacle) {
      if (grid_.IsObstacle(c)) distance_.AddObstacle(c);
    }
    return;
  }
  // Sub-cell points: the hits of this scan (the returns InsertScan counted
  // as hits) summed into their cells; a cell's point is the mean of all the
  // hits it has had. A point that moved by more than a tenth of a cell is
  // restamped (counts 2, 4, 8, ... only, so each cell costs O(log hits)).
  if (grew) {
    Grid2D<CellHits> sums(grid_.limits(), CellHits{});
    const MapLimits& old = hit_sums_.limits();
    for (int j = 0; j < old.height(); ++j) {
      for (int i = 0; i < old.width(); ++i) {
        const CellHits& h = hit_sums_.at(i, j);
        if (h.n == 0) continue;
        const CellIndex to = grid_.limits().WorldToCell(old.CellCenter(CellIndex(i, j)));
        if (sums.Contains(to)) sums.at(to) = h;
      }
    }
    hit_sums_ = std::move(sums);
  }
  const double max_hit = options_.insertion.max_hit_range;
  std::vector<CellIndex> touched;
  for (const mapping::ScanRays::Ray& r : rays.rays) {
    if (!r.hit || (r.end - rays.origin).norm() > max_hit) continue;
    const CellIndex c = grid_.limits().WorldToCell(r.end);
    if (!hit_sums_.Contains(c)) continue;
    CellHits& h = hit_sums_.at(c);
    if (h.n == 0 || (h.n & (h.n - 1)) == 0) touched.push_back(c);
    h.Add(r.end);
  }
  // A cell's surface from the hits of the obstacle cells around it (3 x 3):
  // a wall that runs along a cell boundary splits its hits between two cells,
  // and each cell's own mean would sit off the wall by the noise's half
  // (≈ 0.8 σ) on its side. Its point is the foot of the cell centre on the
  // fitted line; without a line (a corner, a post), its own hits' mean.
  struct Surface {
    Eigen::Vector2d point, normal;
  };
  auto surface = [&](const CellIndex& c) {
    CellHits block;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const CellIndex q = c + CellIndex(di, dj);
        if (!hit_sums_.Contains(q) || !grid_.IsObstacle(q)) continue;
        const CellHits& h = hit_sums_.at(q);
        block.sx += h.sx, block.sy += h.sy, block.sxx += h.sxx, block.sxy += h.sxy,
            block.syy += h.syy, block.n += h.n;
      }
    }
    const CellHits& own = hit_sums_.at(c);
    const Eigen::Vector2d centre = grid_.limits().CellCenter(c);
    if (block.n == 0) return Surface{centre, Eigen::Vector2d::Zero()};
    const Eigen::Vector2d n = block.Normal(options_.sub_cell_min_hits);
    if (n.squaredNorm() == 0) {
      return Surface{own.n > 0 ? own.Mean() : block.Mean(), Eigen::Vector2d::Zero()};
    }
    const Eigen::Vector2d m = block.Mean();
    return Surface{centre - n * n.dot(centre - m), n};
  };
  for (const CellIndex& c : changes.stopped_being_obstacle) {
    if (!grid_.IsObstacle(c)) distance_.RemoveObstacle(c);
  }
  for (const CellIndex& c : changes.became_obstacle) {
    if (grid_.IsObstacle(c) && !distance_.IsObstacle(c)) {
      const Surface f = surface(c);
      distance_.AddObstacle(c, f.point, f.normal);
    }
  }
  // The touched cells are refitted (their neighbours' blocks changed too, but
  // a wall's cells are all hit as it is seen: each is refitted at its own
  // counts, which keeps the restamps to O(log hits) per cell).
  const double min_move = 0.1 * grid_.limits().resolution();
  for (const CellIndex& c : touched) {
    if (!hit_sums_.Contains(c) || !grid_.IsObstacle(c) || !distance_.IsObstacle(c)) continue;
    const Surface f = surface(c);
    const Eigen::Vector2d old_n = distance_.ObstacleNormal(c);
    // A new or lost normal, one turned by more than ~5°, or a moved point.
    const bool normal_changed =
        (f.normal.squaredNorm() > 0) != (old_n.squaredNorm() > 0) ||
        std::abs(f.normal.x() * old_n.y() - f.normal.y() * old_n.x()) > 0.09;
    if (normal_changed || (f.point - distance_.ObstaclePoint(c)).norm() > min_move) {
      distance_.MoveObstaclePoint(c, f.point, f.normal);
    }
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
  if (options_.sub_cell_points) {
    distance_.EnableSubCellPoints();
    hit_sums_ = Grid2D<CellHits>(grid_.limits(), CellHits{});
  }
  for (const MapScan& s : scans) Insert(*s.scan, s.pose);
}

}  // namespace cartomatic::slam
