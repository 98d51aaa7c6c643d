// Slam-O-matic (paper §II): odometry-free SLAM by scan-to-map matching.
//
// For each scan: predict the pose (constant velocity from the last two poses,
// or wheel odometry if given), match the scan against the distance map with
// Nelder–Mead (nelder_mead_scan_matcher.h), and, at keyframes, insert the scan
// into the log-odds grid with its matched pose and stamp the new obstacles into
// the distance map with the look-up table (§II, Fig. 1). No loop closure.
//
// Recovery (beyond the paper; docs/slam.md "Recovery"): when the prediction is
// unreliable (a long gap since the last scan without odometry) or the local
// match is poor or weakly constrained, a correlative branch-and-bound search
// (shared/mapping/correlative_search.h, Hess et al. 2016 §V) over a window
// that grows with the time since the last scan, then Nelder–Mead from its best
// pose; the match with the higher field score (the fraction of points near a
// wall, softly) wins. An unreliable prediction is the last step repeated, and
// its scan is matched with returns up to the search's range (30 m) rather
// than max_match_range: far returns see the ends of corridors.
//
// The map grows in whole tiles as the robot goes: no size to guess.
// Not thread-safe; owned by the SLAM loop.
#ifndef CARTOMATIC_ROBOT_SLAM_SLAM_O_MATIC_H_
#define CARTOMATIC_ROBOT_SLAM_SLAM_O_MATIC_H_

#include <optional>
#include <span>
#include <vector>

#include "shared/core/distance_map.h"
#include "shared/core/occupancy_grid.h"
#include "shared/core/sensor_data.h"
#include "shared/mapping/correlative_search.h"
#include "shared/mapping/nelder_mead_scan_matcher.h"
#include "shared/mapping/scan_insertion.h"

namespace cartomatic::slam {

// When and how widely the front end searches (SlamOMatic::AddScan).
struct RecoveryOptions {
  bool enabled = true;
  // Without odometry, a scan more than this after the previous one (or
  // before it: a clock jump) has no reliable prediction (s): the search is
  // centred on the last pose. Dense logs (MIT CSAIL: 0.2 s) stay below it;
  // logs of corrected keyframes (Intel: 1-14 s) are above it.
  double max_prediction_gap = 0.5;
  double trigger_score = 0.08;     // A local match scoring above this (m) is poor: search.
  bool on_low_confidence = false;  // A weakly constrained local match: search too.
  // The window's half-widths: min + time since the last scan x rate, capped.
  double max_speed = 1.0;            // m/s.
  double max_turn_rate = 1.0;        // rad/s.
  double min_linear_window = 0.3;    // m.
  double max_linear_window = 1.5;    // m.
  double min_angular_window = 0.35;  // rad (20°).
  double max_angular_window = 1.48;  // rad (85°).
  // The search's match replaces the local one when its objective (field
  // score minus the motion prior's penalty) is higher by this.
  double min_field_gain = 0.02;
  // The motion prior (mapping::SearchPrior): the prediction — with an
  // unreliable one, the last step repeated — costs this much field score per
  // m and per rad away from it, in the search and in the choice between the
  // local and the search's match. Breaks ties along corridors whose ends are
  // out of range (docs/slam.md "Recovery").
  double prior_translation_weight = 0.0;  // Field score per m.
  double prior_rotation_weight = 0.0;     // Field score per rad.
  // The search's heading step is chosen for a point this far (m; 0: the
  // farthest point, Hess 2016 Eq. 7).
  double angular_step_range = 10.0;
  // The match field (built from the distance map around the window).
  mapping::SearchFieldOptions field = {.unknown_value = 0.25};
  // min_score, max_points, max_point_range, angular_step; the windows are set per scan.
  // Points up to 30 m (the farthest walls the map holds, insertion's
  // max_insert_range 25 m): far returns see the ends of corridors.
  mapping::CorrelativeSearchOptions search = {
      .max_point_range = 30.0, .max_points = 200, .min_score = 0.3};
};

struct SlamOptions {
  double resolution = 0.05;  // Grid cell size (m).
  // Log-odds model. One hit (p = 0.9, log-odds 2.2) passes half of the maximum
  // (3.5 / 2), so the first scan already gives the matcher a map; two misses
  // take a single hit back out.
  OccupancyGridOptions occupancy = {
      .hit_probability = 0.9, .miss_probability = 0.4, .min_log_odds = -2.0, .max_log_odds = 3.5};
  double distance_radius = 0.30;  // Look-up-table radius of the distance map (m).
  // Returns beyond this are not matched: far points carry the heading error
  // with a long lever arm (m).
  double max_match_range = 15.0;
  // Open space (a hall, a yard around a building; issue 13): with a wheel
  // prediction and fewer than this many returns within max_match_range, the
  // match takes the returns up to the map's insertion range (max_insert_range)
  // instead. The far walls are then the only thing that holds the heading —
  // the wheels' heading drifts fastest of all (tracks skid in turns) — and
  // they are in the map. 0 = never. Without odometry (the offline logs) the
  // near points are kept, as before.
  int open_space_points = 100;
  // The returns counted for open_space_points are thinned at this spacing (m)
  // whatever min_point_spacing is: without thinning (the robots) a building
  // corner near the robot gives hundreds of returns and would hide the open
  // space (mission_open_space: the robots lost their heading in the yard).
  double open_space_spacing = 0.03;
  double min_point_spacing = 0.03;  // Scan points closer than this to the last kept one are
                                    // skipped for matching (m).
  // Keyframes: every insertion also erodes walls a little (misses along
  // grazing beams), so inserting less often drifts less; on MIT CSAIL 0.5 m /
  // 15° beat 0.1 m / 5° (docs/slam.md).
  double keyframe_distance = 0.50;  // Insert a scan after this much travel (m)...
  double keyframe_angle = 0.26;     // ...or this much rotation (rad, 15°)...
  double keyframe_interval = 5.0;   // ...or this much time (s).
  // How keyframes go into the grid: ranges, free-space gaps short of returns
  // (the grazing rule), growth margin. The station inserts with the same rules.
  mapping::ScanInsertionOptions insertion;
  Pose2 sensor_in_robot;                // LIDAR mount in the robot frame.
  double max_odometry_speed = 2.0;      // Odometry steps faster than this are glitches (m/s).
  double max_odometry_turn_rate = 3.0;  // ...or turning faster than this (rad/s).
  mapping::ScanMatcherOptions matcher;  // Nelder–Mead matching.
  RecoveryOptions recovery;             // Wide search when the local match cannot be trusted.
  // A low-confidence match (a corridor with its ends unseen) keeps the
  // odometry's predicted translation along the weakly constrained axis
  // (weak_direction.h). Only a measured prediction: a constant-velocity guess
  // carries no information there (on MIT CSAIL, at 5 Hz, holding it diverged).
  bool hold_weak_axis = true;
  // Sub-cell hit points (docs/slam.md "Sub-cell hit points"): each obstacle
  // cell of the distance map keeps the mean of the hits that fell in it and,
  // when they lie along a line, its normal; the match measures distances to
  // those surfaces instead of to cell centres. Off: the offline logs and the
  // hospital mission measured worse with it (a heading bias; docs/slam.md).
  bool sub_cell_points = false;
  int sub_cell_min_hits = 6;  // A cell's 3 x 3 block needs this many hits for a normal.
};

// What the recovery did for one scan.
struct RecoveryInfo {
  bool unreliable_prediction = false;  // Long gap without odometry.
  bool searched = false;               // The correlative search ran.
  bool found = false;                  // It found a pose above its min_score.
  bool used = false;                   // Its refined match replaced the local one.
  double linear_window = 0.0;          // Half-widths searched (m, rad).
  double angular_window = 0.0;
  // Field score (mean match-field value in [0, 1], correlative_search.h) of
  // the final pose, of the local match and of the search's best lattice pose;
  // -1 when the search did not run.
  double field_score = -1.0;
  double local_field_score = -1.0;
  double search_score = -1.0;
  int64_t scored = 0;   // Leaves scored by the search.
  int64_t lattice = 0;  // Poses of its window lattice.
};

struct SlamUpdate {
  Pose2 pose;                      // Robot pose estimate for this scan.
  Pose2 predicted;                 // Where the prediction put it.
  bool odometry = false;           // The prediction came from wheel odometry.
  mapping::ScanMatchResult match;  // Matcher result (iterations 0 for the first scan).
  bool inserted = false;           // Scan went into the map (keyframe).
  RecoveryInfo recovery;           // The wide search, if it ran.
  double match_range = 0.0;        // Returns up to this range were matched (m).
  bool open_space = false;         // Too few near returns: the far ones were matched too.
};

class SlamOMatic {
 public:
  explicit SlamOMatic(const SlamOptions& options = {}, const Pose2& start = Pose2());

  SlamOMatic(const SlamOMatic&) = delete;
  SlamOMatic& operator=(const SlamOMatic&) = delete;

  // odometry: the robot's wheel-odometry pose at the scan's time, if the caller
  // wants it as the initial guess (its increments are used, not its frame).
  SlamUpdate AddScan(const LaserScan& scan, const std::optional<Pose2>& odometry = std::nullopt);

  // Keyframes go into the map only while insertions are on (the default). A
  // robot that doubts its pose turns them off (robot/node/localisation_monitor.h):
  // scans are still matched, the map is left alone.
  void set_insertions(bool on) { insertions_ = on; }
  bool insertions() const { return insertions_; }

  // The robot's pose was found again (relocalisation) at `stamp`: the estimate
  // jumps there, at rest (no velocity), with `odometry` as the wheels' pose of
  // that moment for the next prediction's increment. The map is unchanged.
  void Relocalise(const Pose2& pose, Time stamp, const std::optional<Pose2>& odometry);

  const OccupancyGrid& grid() const { return grid_; }
  OccupancyGrid& mutable_grid() { return grid_; }
  const DistanceMap& distance_map() const { return distance_; }
  const Pose2& pose() const { return pose_; }
  int scans() const { return scans_; }
  int keyframes() const { return keyframes_; }

  // End points of a scan in the robot frame, thinned by min_point_spacing.
  std::vector<Eigen::Vector2f> ScanPoints(const LaserScan& scan) const;
  // The same within `max_range` (m) instead of max_match_range.
  std::vector<Eigen::Vector2f> ScanPoints(const LaserScan& scan, double max_range) const;

  // Loop-closure hooks (graph_slam.h). Replaces the map by one built from
  // `scans` inserted at their poses (robot poses, world frame), and moves the
  // current pose, the previous one and the last keyframe's by `correction`
  // (applied on the left: pose = correction * pose), so that the prediction
  // and the keyframe spacing carry on in the corrected frame. The scans are
  // borrowed for the call.
  struct MapScan {
    Pose2 pose;
    const LaserScan* scan = nullptr;
  };
  void RebuildMap(std::span<const MapScan> scans, const Pose2& correction);

 private:
  void Insert(const LaserScan& scan, const Pose2& pose);
  // Sets *from_odometry when the odometry increment was used.
  Pose2 Predict(Time stamp, const std::optional<Pose2>& odometry, bool* from_odometry) const;
  // The recovery of one scan (see RecoveryOptions); may replace update->match.
  // `points` are the matcher's (within max_match_range), `search_points` the
  // search's and the field score's (within search.max_point_range).
  void Recover(std::span<const Eigen::Vector2f> points,
               std::span<const Eigen::Vector2f> search_points, double dt, SlamUpdate* update);
  // The match field of the current map around `center`, as far as points
  // `reach` from the robot can land from a window of `linear_window`.
  mapping::SearchField Field(const Pose2& center, double reach, double linear_window) const;

  SlamOptions options_;
  OccupancyGrid grid_;
  DistanceMap distance_;
  Pose2 pose_;
  Pose2 previous_pose_;
  Time stamp_{};
  Time previous_stamp_{};
  std::optional<Pose2> odometry_;
  Pose2 last_keyframe_pose_;
  Time last_keyframe_stamp_{};
  int scans_ = 0;
  int keyframes_ = 0;
  bool insertions_ = true;
  // With sub_cell_points: per cell, the hits inserted into it; the distance
  // map's point is their mean, its normal their scatter's minor axis.
  Grid2D<CellHits> hit_sums_;
};

}  // namespace cartomatic::slam

#endif  // CARTOMATIC_ROBOT_SLAM_SLAM_O_MATIC_H_
