#include "robot/node/relocaliser.h"

#include <algorithm>
#include <cmath>

#include "robot/slam/window_search.h"

namespace cartomatic::node {

Status ValidateRelocaliserOptions(const RelocaliserOptions& o) {
  if (!(o.initial_window > 0.0) || !(o.window_growth >= 0.0) ||
      !(o.max_window >= o.initial_window)) {
    return InvalidArgumentError(
        "relocalisation window: initial_window > 0, window_growth >= 0, max_window >= "
        "initial_window");
  }
  if (!(o.theta_step > 0.0) || o.grid_points < 1 || o.candidates < 1) {
    return InvalidArgumentError("relocalisation: theta_step, grid_points, candidates positive");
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

  slam::WindowSearchOptions w;
  w.enabled = true;
  w.xy_radius = step.window;
  w.xy_step = std::clamp(step.window / 15.0, 0.10, 0.25);
  w.theta_radius = M_PI - 0.5 * options_.theta_step;
  w.theta_step = options_.theta_step;
  w.grid_points = options_.grid_points;
  w.candidates = options_.candidates;
  w.min_gain = 0.0;
  mapping::ScanMatchResult none;
  none.pose = centre_;
  none.score = 1e9;  // Any candidate beats it.
  const slam::WindowSearchResult found =
      slam::SearchWindow(distances, points, centre_, none, w, matcher_);
  step.grid_poses = found.grid_poses;
  if (!found.improved) return step;
  if (Passes(points, grid, distances, found.match, &step)) {
    candidate_ = found.match.pose;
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
