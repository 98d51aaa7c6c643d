// Relocalisation of a robot that lost track (docs/node.md, "Knowing when it
// is lost"): a wide search for the scan in the robot's own map around the
// last good pose, with a window that grows with the time since the loss, then
// Nelder–Mead refinement (paper §II, Eq. 1), accepted only with a high score
// and after the next scans agree.
//
// The wide search is the correlative branch-and-bound search
// (shared/mapping/correlative_search.h) over the full circle of headings: a
// kidnapped robot can face any way. The window is
//   r(t) = min(initial_window + window_growth * t, max_window)
// after t seconds lost (the robot stops while lost, so the offset is bounded
// by what happened before it noticed: a slide, a kidnap, a slip); its best
// lattice pose is refined by Nelder–Mead.
// A relocalisation must be unambiguous: a second search over the whole
// region the robot can be in (max_window around the last good pose), with
// the best pose's neighbourhood (distinct_linear in x and y, distinct_angular
// in heading) excluded, looks for a distinct pose scoring within
// `ambiguity_margin` of the best, or better. One found means the scan fits
// another place about as well (a look-alike room of a repetitive building),
// or better (the true pose lies outside the window so far); the best is then
// not a candidate, and the searches go on as the window grows. The runner-up
// check follows Olson ("Recognizing places using spectrally clustered local
// matches", RAS 2009): a match is trusted when it is both good and unique.
// A candidate is accepted when its refined score and its agreement with the
// map (the fraction of its known points near walls, localisation_monitor.h)
// pass the thresholds, and then `confirm_scans` further scans matched locally
// from it (moved by the wheels' increments) pass them too; a failure drops
// it and the searches go on. Candidates are searched for every
// `attempt_period` of scan time.
//
// Pure bookkeeping: no I/O, no clock (scan stamps are passed in). Not
// thread-safe; owned by the node's thread.
#ifndef CARTOMATIC_ROBOT_NODE_RELOCALISER_H_
#define CARTOMATIC_ROBOT_NODE_RELOCALISER_H_

#include <Eigen/Core>
#include <optional>
#include <span>

#include "robot/node/localisation_monitor.h"
#include "shared/core/distance_map.h"
#include "shared/core/occupancy_grid.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/correlative_search.h"
#include "shared/mapping/nelder_mead_scan_matcher.h"

namespace cartomatic::node {

struct RelocaliserOptions {
  double initial_window = 1.0;    // Window half-width in x and y at the loss (m)...
  double window_growth = 0.5;     // ...growing by this per second lost (m/s)...
  double max_window = 6.0;        // ...up to this (m).
  double theta_step = 0.0;        // Heading step (rad; 0: one cell at the farthest point).
  int search_points = 200;        // Points the search scores (evenly thinned).
  double min_search_score = 0.5;  // Field score the search's best pose must reach (0..1).
  double attempt_period = 1.0;    // Scan time between two wide searches (s).
  // Refined score at most this (m; points on ground the map has not seen
  // count the full truncation, 0.3 m)...
  double accept_score = 0.06;
  double accept_near_fraction = 0.93;  // ...and this fraction of known points near walls...
  int min_known_points = 100;          // ...of at least this many known points...
  // ...and this fraction of all the points near walls: a wrong pose can put
  // the points it cannot explain off the map, where they would not count.
  double accept_near_all = 0.80;
  int confirm_scans = 10;  // Later scans that must agree before it is accepted.
  // A distinct pose (more than distinct_linear (m) away in x or y, or more
  // than distinct_angular (rad) in heading) within max_window scoring at least
  // the best's search score minus this makes the best ambiguous (0..1).
  double ambiguity_margin = 0.05;
  double distinct_linear = 0.5;
  double distinct_angular = 0.35;  // 20°.
  // Lost for longer than this (s of scan time) without an accepted
  // relocalisation: the robot's mission fails (mode failed); 0: never.
  double max_time_lost = 60.0;
};

Status ValidateRelocaliserOptions(const RelocaliserOptions& options);

struct RelocalisationStep {
  bool searched = false;       // A wide search ran on this scan.
  bool accepted = false;       // `pose` is the robot's pose again.
  Pose2 pose;                  // The candidate (accepted, or being confirmed).
  double score = 0.0;          // Its refined score (m).
  double near_fraction = 0.0;  // Of its known points near walls.
  double near_all = 0.0;       // Of all its points near walls.
  double window = 0.0;         // Half-width of the search that found it (m).
  int64_t search_poses = 0;    // Lattice poses the search covered.
  double search_score = 0.0;   // The search's score of its best pose (0..1).
  // The runner-up check found a distinct pose scoring `runner_up_score`
  // (0..1), at least the best's minus ambiguity_margin: no candidate.
  bool ambiguous = false;
  double runner_up_score = 0.0;
};

class Relocaliser {
 public:
  // REQUIRES: ValidateRelocaliserOptions(options).ok().
  explicit Relocaliser(const RelocaliserOptions& options,
                       const mapping::ScanMatcherOptions& matcher);

  // The robot was found lost at `stamp`; `last_good` is the last pose it
  // trusted (the centre of every search).
  void Start(const Pose2& last_good, Time stamp);

  // One scan while lost: its points (robot frame), the own map, and the
  // wheels' pose at the scan (none: no odometry; the robot is assumed still).
  RelocalisationStep OnScan(Time stamp, std::span<const Eigen::Vector2f> points,
                            const OccupancyGrid& grid, const DistanceMap& distances,
                            const std::optional<Pose2>& wheels);

  // Half-width of the window a search at `stamp` would use (m).
  double Window(Time stamp) const;
  bool active() const { return active_; }
  // When the current (or last) loss began.
  Time lost_at() const { return lost_at_; }
  int searches() const { return searches_; }
  // Searches whose best pose the runner-up check rejected.
  int ambiguous_searches() const { return ambiguous_; }

 private:
  bool Passes(std::span<const Eigen::Vector2f> points, const OccupancyGrid& grid,
              const DistanceMap& distances, const mapping::ScanMatchResult& match,
              RelocalisationStep* step) const;

  RelocaliserOptions options_;
  mapping::ScanMatcherOptions matcher_;
  bool active_ = false;
  Pose2 centre_;
  Time lost_at_{};
  std::optional<Time> last_search_;
  int searches_ = 0;
  int ambiguous_ = 0;
  // The candidate being confirmed, with the wheels' pose when it was last matched.
  std::optional<Pose2> candidate_;
  std::optional<Pose2> candidate_wheels_;
  int confirmed_ = 0;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_RELOCALISER_H_
