// Knowing when it is lost: the robot's own estimate of its localisation
// quality from what each scan match says (docs/node.md, "Knowing when it is
// lost").
//
// Slam-O-matic (paper §II) has no notion of failure: Eq. 1 always has a
// minimum, and a robot kidnapped, or one whose matches slide in a large open
// space, keeps inserting scans at a wrong pose and the map breaks for good. Per
// scan the monitor reads
//   - the match score (mean truncated distance of the points, Eq. 1 / n),
//   - the fraction of points within `near_distance` of a map obstacle,
//   - the cost curvature (the weakest translational slope of the match),
//   - the disagreement between the match and the wheels' prediction,
// and classifies the scan as good, weak (too few points or too weakly
// constrained to say) or bad. The state follows with hysteresis, as in the
// localisation monitors of AMCL-based stacks (the "lost" test of Nav2's
// recovery behaviours) and the two-count rule of a debouncer:
//   ok --(1 bad or `degraded_after` weak scans)--> degraded
//   ok/degraded --(`lost_after` bad scans in a row, the estimate `max_jump`
//              off the wheels within `jump_window`, or `max_weak_slide` off
//              them within one spell of weak scans)--> lost
// A scan whose match jumps more than `bad_odometry_offset` (or
// `bad_odometry_turn`) from the wheels is bad, and so is every later scan
// while the estimate stays that far from where the wheels put it since the
// jump: a false fit that then matches well (a kidnap onto a look-alike place
// within max_jump) is `lost_after` bad scans, not one.
//   degraded --(`recover_after` good scans in a row)--> ok
//   lost --(an accepted relocalisation, then `recover_after` good scans)--> ok
// The quality figure is a smoothed product of the near fraction and the
// constraint (1 = every point on the map, well constrained).
//
// Pure bookkeeping: no I/O, no clock (scan stamps are passed in). Not
// thread-safe; owned by the node's thread.
#ifndef CARTOMATIC_ROBOT_NODE_LOCALISATION_MONITOR_H_
#define CARTOMATIC_ROBOT_NODE_LOCALISATION_MONITOR_H_

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "shared/core/distance_map.h"
#include "shared/core/fleet.h"
#include "shared/core/occupancy_grid.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

// What one scan's match says about the localisation.
struct LocalisationEvidence {
  Time stamp{};
  int points = 0;            // Scan points matched.
  double match_score = 0.0;  // Mean truncated distance (m), ScanMatchResult::score.
  // Agreement with the map (MapAgreement): of the points that fall on known
  // cells, the fraction within near_distance of an obstacle; the others lie
  // in space the map has seen free. Points on unknown cells are new ground.
  int known_points = 0;
  double near_fraction = 1.0;
  double translation_slope = 0;  // ScanMatchResult::translation_slope (m/m).
  // Estimate minus the wheels' prediction, when the prediction came from the
  // wheels: translation (world frame, m) and heading (rad).
  std::optional<Eigen::Vector2d> odometry_offset;
  std::optional<double> odometry_turn;
};

struct LocalisationMonitorOptions {
  double near_distance = 0.10;       // A point "on the map" is this close to an obstacle (m).
  int min_points = 60;               // Fewer (known) points say little: the scan is weak.
  double good_score = 0.08;          // Good: score at most this (m)...
  double good_near_fraction = 0.60;  // ...and at least this fraction on the map.
  // Bad: at most this fraction of the known points on walls (the score is no
  // test of badness: points on new ground raise it as much as a wrong pose)...
  double bad_near_fraction = 0.35;
  double bad_odometry_offset = 0.25;    // ...or the match this far from the wheels (m)...
  double bad_odometry_turn = 0.35;      // ...or turned this far from them (rad).
  double min_translation_slope = 0.08;  // Below: weakly constrained (weak scan).
  int degraded_after = 40;              // Weak scans in a row before degraded (1 s at 40 Hz).
  int lost_after = 12;                  // Bad scans in a row before lost (0.3 s at 40 Hz).
  int recover_after = 20;               // Good scans in a row to be ok again.
  // Weak scans add up the estimate's offset from the wheels' prediction (as
  // vectors: noise random-walks, a slide adds up); this much within one weak
  // spell means the estimate slid away from the wheels (m).
  double max_weak_slide = 1.0;
  // Every scan adds its offset from the wheels to a sum over the last
  // `jump_window` seconds; more than `max_jump` there means the estimate
  // jumped (a false match: a kidnap, a repeated corridor) even if the scans
  // match well at the new place.
  double jump_window = 3.0;    // s
  double max_jump = 0.5;       // m
  double quality_alpha = 0.1;  // Exponential smoothing of the quality figure.
};

// Validates the options (counts positive, fractions in [0, 1], thresholds ordered).
Status ValidateLocalisationMonitorOptions(const LocalisationMonitorOptions& options);

enum class ScanVerdict : uint8_t { kGood, kWeak, kBad };

struct LocalisationAssessment {
  LocalisationState state = LocalisationState::kOk;
  double quality = 1.0;  // 0..1, smoothed.
  ScanVerdict last = ScanVerdict::kGood;
  std::string reason;    // Why the state is what it is ("", or e.g. "12 scans off the map").
  bool changed = false;  // The state changed with this scan.
};

struct MapAgreement {
  int near = 0;           // Points within near_distance of an obstacle.
  int contradicting = 0;  // Points on known free cells farther from every obstacle.
  int unknown = 0;        // Points on cells the map does not know.
  int known() const { return near + contradicting; }
  double near_fraction() const { return known() == 0 ? 1.0 : static_cast<double>(near) / known(); }
};

// How `points` (robot frame) at `pose` agree with the map. Pure.
MapAgreement MeasureMapAgreement(const OccupancyGrid& grid, const DistanceMap& distances,
                                 std::span<const Eigen::Vector2f> points, const Pose2& pose,
                                 double near_distance);

class LocalisationMonitor {
 public:
  // REQUIRES: ValidateLocalisationMonitorOptions(options).ok().
  explicit LocalisationMonitor(const LocalisationMonitorOptions& options = {});

  // One scan's evidence, in stamp order. Returns the state after it.
  const LocalisationAssessment& Observe(const LocalisationEvidence& evidence);

  // The relocalisation found the pose again: lost -> degraded (ok after
  // recover_after good scans). No effect unless lost.
  void Relocalised();

  // The classification of one scan alone. Pure.
  ScanVerdict Classify(const LocalisationEvidence& evidence, std::string* why) const;

  const LocalisationAssessment& assessment() const { return assessment_; }
  LocalisationState state() const { return assessment_.state; }
  bool lost() const { return assessment_.state == LocalisationState::kLost; }
  // Times lost so far, and the stamp the current loss started (when lost).
  int losses() const { return losses_; }
  std::optional<Time> lost_since() const { return lost_since_; }

 private:
  void Set(LocalisationState state, std::string reason);

  LocalisationMonitorOptions options_;
  LocalisationAssessment assessment_;
  int good_streak_ = 0;
  int bad_streak_ = 0;
  int weak_streak_ = 0;
  Eigen::Vector2d weak_slide_ = Eigen::Vector2d::Zero();  // Sum of the offsets in the spell.
  std::deque<std::pair<Time, Eigen::Vector2d>> recent_;   // Offsets within jump_window.
  Eigen::Vector2d recent_sum_ = Eigen::Vector2d::Zero();
  int losses_ = 0;
  std::optional<Time> lost_since_;
  // A jump from the wheels that the estimate has not come back from: the
  // offsets summed since the jump (m, rad).
  struct HeldJump {
    Eigen::Vector2d offset = Eigen::Vector2d::Zero();
    double turn = 0.0;
  };
  std::optional<HeldJump> held_jump_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_LOCALISATION_MONITOR_H_
