// Graph SLAM: Slam-O-matic's front end (paper §II, slam_o_matic.h) with the
// loop-closure back end (shared/mapping/loop_closure.h; Hess et al. 2016,
// Konolige et al. 2010), which the paper's system does not have (its Fig. 3:
// "created without loop closure").
//
// Every keyframe the front end inserts becomes a node of the pose graph and
// is searched for closures against older submaps. After each optimisation
// the front end's map is rebuilt from the optimised keyframe poses and its
// current pose is moved by the last keyframe's correction, so that it goes on
// matching against a consistent map. A scan that is not a keyframe keeps its
// pose relative to the keyframe before it, so it gets that keyframe's
// correction (Trajectory()).
//
// Final refinement (docs/slam.md "Refinement"): after the final optimisation
// every scan's pose — keyframe or not — is refined for sub-cell accuracy by
// point-to-line ICP (shared/mapping/scan_refinement.h; Censi 2008) against
// the line elements of the raw keyframe points at their optimised poses.
//
// Not thread-safe; owned by the SLAM loop. Deterministic.
#ifndef CARTOMATIC_ROBOT_SLAM_GRAPH_SLAM_H_
#define CARTOMATIC_ROBOT_SLAM_GRAPH_SLAM_H_

#include <optional>
#include <vector>

#include "robot/slam/slam_o_matic.h"
#include "shared/mapping/loop_closure.h"
#include "shared/mapping/scan_refinement.h"

namespace cartomatic::slam {

// The final refinement of every scan's pose (Finish()).
struct ScanRefinementOptions {
  bool enabled = true;
  // Passes in which the keyframes are first refined against the line map of
  // every keyframe (then the map is rebuilt from the refined poses).
  int keyframe_passes = 0;
  // Before the scans are refined, re-solve a copy of the graph with an ICP
  // edge beside each odometry edge (the keyframe against the one before) and
  // each closure (the keyframe against the submap's keyframes).
  // Build the output map again from the keyframes at their refined poses
  // (final_map()), so that the map and the trajectory agree.
  bool rebuild_final_map = true;
  bool icp_edges = false;
  double icp_edge_sigma_xy = 0.01;      // m.
  double icp_edge_sigma_theta = 0.003;  // rad.
  mapping::LineMapOptions map;
  mapping::RefineOptions icp;
};

// OK, or INVALID_ARGUMENT naming the first bad field.
Status ValidateScanRefinementOptions(const ScanRefinementOptions& options);

struct ScanRefinementStats {
  int scans = 0;     // Refined.
  int accepted = 0;  // Of which the correction was kept.
  int keyframe_passes = 0;
  int icp_edges = 0;      // Added to the re-solved graph.
  int line_elements = 0;  // Of the last line map.
  double seconds = 0.0;
  double map_seconds = 0.0;  // Rebuilding the final map.
};

// The back end's defaults for one robot's log: LoopClosureOptions' own
// (which the station uses), but
//  - submaps hold returns within 15 m only — what the front end matches
//    (SlamOptions::max_match_range); on MIT CSAIL the same figures as 25 m,
//    any CPU saving within the shared machine's noise;
//  - a closure's refined mean point distance may reach 0.045 m (not 0.035):
//    on MIT CSAIL 60 closures instead of 41, loop revisits 0.0367 -> 0.0352 m;
//    Intel and Mines exp2 unchanged (docs/slam.md, "Refinement").
inline mapping::LoopClosureOptions GraphSlamClosureDefaults() {
  mapping::LoopClosureOptions o;
  o.insertion.max_insert_range = 15.0;
  o.max_refined_distance = 0.045;
  return o;
}

struct GraphSlamOptions {
  bool loop_closure = true;  // false: the paper's plain method (front end only).
  mapping::LoopClosureOptions closure = GraphSlamClosureDefaults();
  // Rebuild the front end's map after each optimisation. Off by default: on
  // MIT CSAIL it cost 0.9 s per rebuild and gave no better figures
  // (docs/slam.md "Loop closure").
  bool rebuild_map = false;
  // With loop closure on: the final refinement of every scan.
  ScanRefinementOptions refinement;
};

struct GraphSlamUpdate {
  SlamUpdate front;        // What the front end did (its pose before any correction).
  bool optimized = false;  // The graph was solved after this scan.
};

class GraphSlam {
 public:
  // REQUIRES: ValidateLoopClosureOptions(options.closure) is OK.
  GraphSlam(const SlamOptions& slam_options, const GraphSlamOptions& options,
            const Pose2& start = Pose2());

  GraphSlam(const GraphSlam&) = delete;
  GraphSlam& operator=(const GraphSlam&) = delete;

  GraphSlamUpdate AddScan(const LaserScan& scan,
                          const std::optional<Pose2>& odometry = std::nullopt);

  // The final optimisation (and map rebuild), then the refinement. Returns
  // the optimisation's summary (zeros with loop closure off).
  mapping::PoseGraphSummary Finish();

  // One pose per scan added, with the corrections so far.
  std::vector<Pose2> Trajectory() const;
  const SlamOMatic& front_end() const { return front_; }
  const mapping::LoopClosure& loop_closure() const { return back_; }
  int map_rebuilds() const { return rebuilds_; }
  double rebuild_seconds() const { return rebuild_seconds_; }
  const ScanRefinementStats& refinement_stats() const { return refine_stats_; }
  // After Finish() with the refinement and rebuild_final_map: the occupancy
  // grid of every keyframe at its refined pose (the front end's options);
  // nullopt otherwise (use front_end().grid()).
  const std::optional<OccupancyGrid>& final_map() const { return final_map_; }

 private:
  void ApplyOptimization();
  void Refine();
  std::vector<Pose2> SolveWithIcpEdges();  // The keyframes' re-solved poses.

  SlamOptions slam_options_;
  GraphSlamOptions options_;
  SlamOMatic front_;
  mapping::LoopClosure back_;
  // Front-end frame -> the frame of its first keyframe's chain: the
  // accumulated corrections, undone so that the back end sees one continuous
  // odometry.
  Pose2 correction_;
  int last_node_ = -1;
  Pose2 last_keyframe_front_;  // The last keyframe's front-end pose (current frame).
  struct ScanRecord {
    int node;      // The keyframe at or before the scan.
    Pose2 offset;  // The scan's pose in that keyframe's frame.
  };
  std::vector<ScanRecord> scans_;
  std::vector<Pose2> plain_;  // Front-end poses (loop closure off).
  // Every scan's points (robot frame), kept for the refinement.
  std::vector<std::vector<Eigen::Vector2f>> scan_points_;
  std::vector<Pose2> refined_;      // After Finish() with the refinement.
  std::vector<int> keyframe_scan_;  // Node -> index of its scan.
  std::optional<OccupancyGrid> final_map_;
  ScanRefinementStats refine_stats_;
  int rebuilds_ = 0;
  double rebuild_seconds_ = 0.0;
};

}  // namespace cartomatic::slam

#endif  // CARTOMATIC_ROBOT_SLAM_GRAPH_SLAM_H_
