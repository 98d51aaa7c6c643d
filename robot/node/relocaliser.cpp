#include "robot/node/relocaliser.h"

#include <algorithm>
#include <cmath>

namespace cartomatic::node {

Status ValidateRelocaliserOptions(const RelocaliserOptions& o) {
  if (!(o.initial_window > 0.0) || !(o.window_growth >= 0.0) ||
      !(o.max_window >= o.initial_window)) {
    return InvalidArgumentError(
        "relocalisation window: initial_window > 0, window_growth >= 0, max_window >= "
        "initial_window");
  }
  if (!(o.theta_step >= 0.0) || o.search_points < 1 ||
      !(o.min_search_score >= 0.0 && o.min_search_score <= 1.0)) {
    return InvalidArgumentError(
        "relocalisation: theta_step >= 0, search_points >= 1, min_search_score in [0, 1]");
  }
  if (!(o.attempt_period > 0.0)) return InvalidArgumentError("attempt_period must be positive");
  if (!(o.accept_score > 0.0) ||
      !(o.accept_near_fraction >= 0.0 && o.accept_near_fraction <= 1.0)) {
    return InvalidArgumentError("accept_score > 0 and accept_near_fraction in [0, 1]");
  }
  if (!(o.accept_near_all >= 0.0 && o.accept_near_all <= 1.0)) {
    return InvalidArgumentError("accept_near_all must be in [0, 1]");
  }
  if (o.min_known_points < 1 || o.confirm_scans < 0) {
    return InvalidArgumentError("min_known_points >= 1 and confirm_scans >= 0");
  }
  if (!(o.max_time_lost >= 0.0) || !std::isfinite(o.max_time_lost)) {
    return InvalidArgumentError("relocalisation: max_time_lost must be >= 0 (s; 0: never)");
  }
  if (!(o.ambiguity_margin >= 0.0 && o.ambiguity_margin <= 1.0)) {
    return InvalidArgumentError("relocalisation: ambiguity_margin must be in [0, 1]");
  }
  if (!(o.distinct_linear > 0.0) || !std::isfinite(o.distinct_linear) ||
      !(o.distinct_angular > 0.0) || !(o.distinct_angular <= M_PI)) {
    return InvalidArgumentError(
        "relocalisation: distinct_linear > 0 (m) and distinct_angular in (0, pi] (rad)");
  }
  return Status::Ok();
}

Relocaliser::Relocaliser(const RelocaliserOptions& options,
                         const mapping::ScanMatcherOptions& matcher)
    : options_(options), matcher_(matcher) {
  CARTO_CHECK(ValidateRelocaliserOptions(options).ok());
  matcher_.heading_seeds = 0;
}

void Relocaliser::Start(const Pose2& last_good, Time stamp) {
  active_ = true;
  centre_ = last_good;
  lost_at_ = stamp;
  last_search_.reset();
  candidate_.reset();
  candidate_wheels_.reset();
  confirmed_ = 0;
}

double Relocaliser::Window(Time stamp) const {
  const double t = std::max(0.0, ToSeconds(stamp) - ToSeconds(lost_at_));
  return std::min(options_.initial_window + options_.window_growth * t, options_.max_window);
}

bool Relocaliser::Passes(std::span<const Eigen::Vector2f> points, const OccupancyGrid& grid,
                         const DistanceMap& distances, const mapping::ScanMatchResult& match,
                         RelocalisationStep* step) const {
  // The same "near a wall" distance as the monitor's default.
  const MapAgreement agreement = MeasureMapAgreement(grid, distances, points, match.pose,
                                                     LocalisationMonitorOptions{}.near_distance);
  step->pose = match.pose;
  step->score = match.score;
  step->near_fraction = agreement.near_fraction();
  step->near_all = static_cast<double>(agreement.near) / static_cast<double>(points.size());
  return agreement.known() >= options_.min_known_points && match.score <= options_.accept_score &&
         agreement.near_fraction() >= options_.accept_near_fraction &&
         step->near_all >= options_.accept_near_all;
}

RelocalisationStep Relocaliser::OnScan(Time stamp, std::span<const Eigen::Vector2f> points,
                                       const OccupancyGrid& grid, const DistanceMap& distances,
                                       const std::optional<Pose2>& wheels) {
  RelocalisationStep step;
  if (!active_ || points.empty()) return step;

  if (candidate_) {
    // Confirm: match this scan locally from the candidate moved by the wheels.
    Pose2 guess = *candidate_;
    if (wheels && candidate_wheels_) guess = guess * Between(*candidate_wheels_, *wheels);
    const mapping::ScanMatchResult m = mapping::MatchScan(distances, points, guess, matcher_);
    if (Passes(points, grid, distances, m, &step)) {
      candidate_ = m.pose;
      candidate_wheels_ = wheels;
      if (++confirmed_ >= options_.confirm_scans) {
        step.accepted = true;
        active_ = false;
        candidate_.reset();
      }
      return step;
    }
    candidate_.reset();  // Did not hold: search again.
    confirmed_ = 0;
  }

  if (last_search_ && ToSeconds(stamp) - ToSeconds(*last_search_) < options_.attempt_period) {
    return step;
  }
  last_search_ = stamp;
  ++searches_;
  step.searched = true;
  step.window = Window(stamp);

  mapping::CorrelativeSearchOptions search;
  search.linear_window = step.window;
  search.angular_window = M_PI;
  search.angular_step = options_.theta_step;
  search.max_points = options_.search_points;
  search.min_score = options_.min_search_score;
  // One field for both searches: the region the robot can be in, and the
  // scan's reach beyond it.
  double reach = 0.0;
  for (const Eigen::Vector2f& p : points) reach = std::max(reach, double(p.norm()));
  reach =
      std::min(reach, search.max_point_range) + options_.max_window + grid.limits().resolution();
  const Eigen::Vector2d c = centre_.translation();
  const mapping::SearchField field = mapping::SearchField::FromDistanceMap(
      distances, {}, c.array() - reach, c.array() + reach, &grid);
  const mapping::CorrelativeMatch found = mapping::SearchPose(field, points, centre_, search);
  step.search_poses = found.lattice;
  if (!found.found) return step;
  step.pose = found.pose;
  step.search_score = found.score;

  // Unambiguous: no distinct pose of the whole region scores about as well.
  mapping::CorrelativeSearchOptions runner_up = search;
  runner_up.linear_window = options_.max_window;
  runner_up.min_score = std::max(0.0, found.score - options_.ambiguity_margin);
  const mapping::SearchExclusion exclusion{.poses = {found.pose},
                                           .linear = options_.distinct_linear,
                                           .angular = options_.distinct_angular};
  const mapping::CorrelativeMatch other =
      mapping::SearchPose(field, points, centre_, runner_up, exclusion);
  step.search_poses += other.lattice;
  if (other.found) {
    step.ambiguous = true;
    step.runner_up_score = other.score;
    ++ambiguous_;
    return step;
  }
  const mapping::ScanMatchResult match =
      mapping::MatchScan(distances, points, found.pose, matcher_);
  if (Passes(points, grid, distances, match, &step)) {
    candidate_ = match.pose;
    candidate_wheels_ = wheels;
    confirmed_ = 0;
    if (options_.confirm_scans == 0) {
      step.accepted = true;
      active_ = false;
      candidate_.reset();
    }
  }
  return step;
}

}  // namespace cartomatic::node
