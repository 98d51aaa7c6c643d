// Loop closure: the back end of graph SLAM over keyframes and submaps
// (Hess et al., "Real-time loop closure in 2D LIDAR SLAM", ICRA 2016, §IV–V;
// Konolige et al. 2010 for the graph), for one robot (robot/slam/graph_slam.h)
// and for the station joining every robot's trajectory.
//
// Keyframes (a stamp, the front end's pose, the scan) become nodes of a
// PoseGraph; consecutive keyframes of a trajectory are joined by odometry
// edges (the front end's relative motion; information from its match
// confidence). Every `submap_keyframes` consecutive keyframes of a trajectory
// form a submap, anchored to its first keyframe's node. When a finished
// submap is first searched it is built at its keyframes' estimates then (and
// again after it was freed to bound the memory, max_built_submap_bytes): an
// obstacle grid of their matching points (or, with submap_free_space, an
// occupancy grid of their scans), its DistanceMap (Nelder–Mead refinement)
// and SearchField (the correlative search). Each new keyframe is searched against the finished
// submaps near it within its pose uncertainty, a window that grows with the distance travelled
// since the trajectory's last accepted closure; the best lattice pose is refined by MatchScan on
// the submap's distance map.
//
// Verification, so that a false closure never bends the map:
//   1. score: the search's field score at least search.min_score and the
//      refined mean point distance at most max_refined_distance;
//   2. consistency: the closure must agree with the current estimate within
//      the uncertainty window (it was searched there) — and after each solve
//      a closure whose chi² exceeds max_closure_chi2 is removed and the graph
//      solved again (the robust loss keeps its pull small meanwhile).
// Solves run every `optimize_every` accepted closures and once at the end
// (Optimize()).
//
// Several trajectories (robot ids) share one graph; a trajectory's first
// keyframe is a fixed node at its given pose (robots start at known poses)
// when anchor_trajectories is set, else only the first trajectory is fixed.
// Keyframes may arrive late or out of order (a robot uploading old keyframes
// after a reconnect): a keyframe is joined by odometry edges to its
// neighbours in `sequence` order within its trajectory, and only keyframes
// that extend their trajectory enter submaps.
//
// Not thread-safe. Deterministic: the same keyframes in the same order give
// the same closures and poses, bit for bit.
#ifndef CARTOMATIC_SHARED_MAPPING_LOOP_CLOSURE_H_
#define CARTOMATIC_SHARED_MAPPING_LOOP_CLOSURE_H_

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "shared/core/distance_map.h"
#include "shared/core/occupancy_grid.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"
#include "shared/mapping/correlative_search.h"
#include "shared/mapping/nelder_mead_scan_matcher.h"
#include "shared/mapping/pose_graph.h"
#include "shared/mapping/scan_insertion.h"

namespace cartomatic::mapping {

struct LoopClosureKeyframe {
  int trajectory = 0;    // Robot id.
  int64_t sequence = 0;  // Order along the trajectory (increasing; gaps allowed).
  Time stamp{};
  // The front end's pose, in the front end's own continuous frame: only the
  // relative motion between keyframes of a trajectory is used, and the first
  // keyframe's pose places the trajectory.
  Pose2 pose;
  Pose2 sensor_in_robot;                // LIDAR mount.
  LaserScan scan;                       // For the submap (sensor frame).
  std::vector<Eigen::Vector2f> points;  // Robot frame, for matching.
  bool low_confidence = false;          // The front end's match was weakly constrained.
};

struct LoopClosureOptions {
  int submap_keyframes = 10;  // Keyframes per submap.
  double resolution = 0.05;   // Submap cell size (m).
  OccupancyGridOptions occupancy = {
      .hit_probability = 0.9, .miss_probability = 0.4, .min_log_odds = -2.0, .max_log_odds = 3.5};
  // false: a submap's obstacles are its keyframes' matching points (fast);
  // true: whole scans are inserted with free space (InsertScan), which clears
  // stray hits, at about 10x the cost.
  bool submap_free_space = false;
  ScanInsertionOptions insertion;  // With submap_free_space.
  double distance_radius = 0.30;   // Submap distance maps (m).
  // 6 levels (blocks up to 1.6 m) build faster than 7 and search as fast on
  // MIT CSAIL (docs/benchmarks.md).
  SearchFieldOptions field = {.levels = 6};
  // min_score, max_points, max_point_range, angular_step; the windows are set
  // per keyframe. A 0.01 rad heading step (a point 5 m out moves by one cell;
  // Hess's Eq. 7 would give 0.0033 rad for 15 m) halves the search and the
  // refinement recovers the rest: same closures and figures on CSAIL.
  CorrelativeSearchOptions search = {.angular_step = 0.01, .max_points = 100, .min_score = 0.6};
  ScanMatcherOptions refine;
  // Uncertainty window: min + growth x distance travelled since the
  // trajectory's last accepted closure, capped.
  double min_linear_window = 0.3;       // m.
  double linear_window_growth = 0.05;   // m per m travelled.
  double max_linear_window = 3.0;       // m.
  double min_angular_window = 0.10;     // rad.
  double angular_window_growth = 0.01;  // rad per m travelled.
  double max_angular_window = 0.50;     // rad.
  // A submap is a candidate when one of its keyframes is within this of the
  // keyframe's estimate plus the window (m).
  double candidate_distance = 3.0;
  // Submaps of the keyframe's own trajectory that end fewer than this many
  // keyframes before it are not searched (the front end already holds them).
  int min_sequence_gap = 20;
  int max_searches_per_keyframe = 2;  // Nearest candidate submaps first.
  // Only every search_every-th keyframe of a trajectory is searched
  // (Cartographer samples its nodes likewise); consecutive keyframes see
  // nearly the same place, so their closures carry nearly the same
  // information.
  int search_every = 2;
  double max_refined_distance = 0.035;  // Refined mean point distance (m) a closure must meet.
  // Edge noise (standard deviations).
  double odometry_sigma_xy = 0.02;      // m per keyframe step.
  double odometry_sigma_theta = 0.005;  // rad per keyframe step.
  double low_confidence_factor = 5.0;   // Odometry sigma x this after a weak match.
  double closure_sigma_xy = 0.03;       // m.
  double closure_sigma_theta = 0.01;    // rad.
  double max_closure_chi2 = 50.0;       // After a solve, closures above are removed.
  int optimize_every = 5;               // Accepted closures between solves.
  // An accepted closure that moves its keyframe this far from the current
  // estimate (m, or a tenth of it in rad) is solved at once, so that the
  // next keyframes are searched from corrected estimates.
  double solve_on_correction = 0.10;
  bool anchor_trajectories = true;  // Every trajectory's first keyframe is fixed.
  PoseGraphOptions solver;
  // Memory of the built submaps (their distance maps and search fields, ~11
  // bytes a cell) held at once, in bytes; 0: no bound. Beyond it the least
  // recently searched submaps are freed, and built again (at the estimates
  // then) when next searched. A whole-floor mission builds hundreds of
  // submaps of a few MB each; without a bound the station's memory grows
  // with the mission (docs/benchmarks.md, "int12").
  int64_t max_built_submap_bytes = int64_t{128} << 20;
};

// OK, or INVALID_ARGUMENT naming the first bad field.
Status ValidateLoopClosureOptions(const LoopClosureOptions& options);

struct LoopClosureStats {
  int keyframes = 0;
  int submaps = 0;            // Finished submaps.
  int64_t searches = 0;       // Correlative searches run.
  int closures_found = 0;     // Passed the score checks.
  int rejected_score = 0;     // Search or refinement too poor.
  int rejected_residual = 0;  // Removed after a solve (large chi²).
  int closures = 0;           // In the graph now.
  int optimizations = 0;
  double search_seconds = 0.0;     // Building submap fields, searching, refining.
  double submap_seconds = 0.0;     // Of which building the submaps (grid, distance map, field).
  int64_t submap_cells = 0;        // Cells of the finished submaps' grids.
  int64_t submap_builds = 0;       // Submaps built, rebuilds after a release included.
  int64_t submap_releases = 0;     // Built submaps freed for max_built_submap_bytes.
  int64_t built_submap_bytes = 0;  // Held now.
  int64_t peak_built_submap_bytes = 0;  // The most held at once.
  double solve_seconds = 0.0;           // Total of the solves.
  double max_solve_seconds = 0.0;
};

class LoopClosure {
 public:
  explicit LoopClosure(const LoopClosureOptions& options = {});

  LoopClosure(const LoopClosure&) = delete;
  LoopClosure& operator=(const LoopClosure&) = delete;
  ~LoopClosure();

  // Adds a keyframe, searches it for closures and, every optimize_every
  // closures, solves the graph. Returns true when the graph was solved (every
  // keyframe's pose may have moved). INVALID_ARGUMENT for a keyframe whose
  // (trajectory, sequence) is already in the graph.
  Result<bool> AddKeyframe(const LoopClosureKeyframe& keyframe);

  // Solves the graph (with the residual check); the final optimisation.
  PoseGraphSummary Optimize();

  int num_keyframes() const { return static_cast<int>(keyframes_.size()); }
  // Keyframes in arrival order; node k of the graph is keyframe k.
  const LoopClosureKeyframe& keyframe(int node) const { return keyframes_[node]; }
  const Pose2& pose(int node) const { return graph_.poses()[node]; }
  // The node of a keyframe, if it was added.
  std::optional<int> node(int trajectory, int64_t sequence) const;
  const PoseGraph& graph() const { return graph_; }
  const LoopClosureStats& stats() const { return stats_; }

 private:
  struct Submap {
    int trajectory = 0;
    std::vector<int> nodes;  // Keyframes, in sequence order; the first is the anchor.
    int64_t first_sequence = 0;
    int64_t last_sequence = 0;
    // Built when first searched (most submaps of a long run never are), from
    // the keyframes' estimates then; only what the search and the refinement
    // read is kept.
    bool built = false;
    Pose2 anchor_at_build;  // The anchor's estimate when it was built: the field's frame.
    std::optional<SearchField> field;
    std::optional<DistanceMap> distance;
    int64_t bytes = 0;      // Of field and distance while built.
    int64_t last_used = 0;  // The search count when it was last searched.
  };
  struct Trajectory {
    std::map<int64_t, int> nodes;  // Sequence -> node.
    int64_t last_sequence = 0;
    double travelled = 0.0;  // Since the last accepted closure that was solved (m).
    bool closed = false;     // A closure was accepted since the last solve.
    std::vector<int> open_submap;
    int64_t extended = 0;  // Keyframes that extended the trajectory.
  };

  void AddToSubmap(Trajectory& t, int node);
  void Build(Submap& submap);
  // Frees the least recently searched built submaps other than `keep` until
  // the built ones fit max_built_submap_bytes.
  void ReleaseSubmaps(const Submap& keep);
  void SearchClosures(int node);
  PoseGraphSummary Solve();
  Eigen::Matrix3d Information(double sigma_xy, double sigma_theta) const;

  LoopClosureOptions options_;
  PoseGraph graph_;
  std::vector<LoopClosureKeyframe> keyframes_;
  std::map<int, Trajectory> trajectories_;
  std::vector<std::unique_ptr<Submap>> submaps_;  // Finished ones, in finishing order.
  LoopClosureStats stats_;
  int pending_closures_ = 0;
  bool solve_now_ = false;  // A closure corrected its keyframe by much (solve_on_correction).
};

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_LOOP_CLOSURE_H_
