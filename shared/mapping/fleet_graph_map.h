// The mission's central map as the 2012 system computed it (paper §V: the
// robots send their data and the central station builds one map), made
// globally consistent: one pose graph over every robot's keyframes, with
// loop closures within a robot's trajectory and between robots' trajectories,
// solved by sparse pose adjustment (loop_closure.h: Hess et al., ICRA 2016,
// §IV–V; Konolige et al., IROS 2010), and the map rebuilt from the optimised
// poses (global_map.h).
//
// Trajectory = robot id. Robots start at known poses in the mission frame,
// so each trajectory's first keyframe is a fixed node at its pose (the graph
// is anchored from the first scan of every robot); the odometry edges are the
// robot's own front-end motion between consecutive keyframes (by seq, so late
// or out-of-order keyframes join their neighbours). Closures against another
// robot's submaps are what join the trajectories: the same wall seen by two
// robots whose front ends drifted apart becomes one wall.
//
// A keyframe not yet in the graph, or between solves, is placed by its
// robot's correction: the optimised pose of its nearest keyframe (by seq) in
// the graph times that keyframe's front-end pose inverted, applied to its own
// front-end pose (Corrected()).
//
// Not thread-safe: the station runs it on its own worker thread
// (gcs_server/station/station_graph.h). Deterministic: the same keyframes in
// the same order give the same poses and map.
#ifndef CARTOMATIC_SHARED_MAPPING_FLEET_GRAPH_MAP_H_
#define CARTOMATIC_SHARED_MAPPING_FLEET_GRAPH_MAP_H_

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/mapping/global_map.h"
#include "shared/mapping/loop_closure.h"
#include "shared/mapping/pose_graph.h"

namespace cartomatic::mapping {

struct FleetGraphMapOptions {
  // Every trajectory anchored (robots start at known poses).
  LoopClosureOptions closure = StationLoopClosureOptions();
  GlobalMapOptions map;  // The rebuilt map's (the station's live map options).
  // Matching points: scan end points in the robot frame, thinned to this
  // spacing (m) and at most this range (m), as the robots' front end does.
  double point_spacing = 0.03;
  double max_point_range = 15.0;

  // The station's defaults: LoopClosureOptions with every trajectory anchored
  // and fewer solves (closures are many with five robots).
  static LoopClosureOptions StationLoopClosureOptions();
};

// OK, or kInvalidArgument naming the first bad field.
Status ValidateFleetGraphMapOptions(const FleetGraphMapOptions& options);

struct FleetGraphStats {
  int keyframes = 0;  // In the graph.
  int robots = 0;     // Trajectories.
  int nodes = 0;
  int edges = 0;
  int closures = 0;              // Closure edges in the graph now...
  int inter_robot_closures = 0;  // ...of which between two robots.
  int rejected = 0;              // Closures refused (score) or removed (residual).
  int optimizations = 0;
  double last_solve_ms = 0.0;  // Wall time of the last solve.
  double max_solve_ms = 0.0;
  double total_solve_ms = 0.0;
  double search_s = 0.0;  // Submaps, correlative searches and refinements, in total.
  // The closure search's built submaps (LoopClosureOptions::max_built_submap_bytes).
  int64_t built_submap_bytes = 0;       // Held now.
  int64_t peak_built_submap_bytes = 0;  // The most held at once.
  int64_t submap_releases = 0;          // Freed for the bound (built again when searched).
  // Mission time (s) of the newest keyframe in the graph at the last solve.
  std::optional<double> last_optimized_t;
};

// A keyframe's optimised trajectory sample.
struct OptimizedPose {
  int robot = 0;
  uint32_t seq = 0;
  Time stamp{};
  Pose2 front_end;  // As the robot estimated it.
  Pose2 optimized;
};

class FleetGraphMap {
 public:
  explicit FleetGraphMap(const FleetGraphMapOptions& options = {});

  // Adds a robot's keyframe (its front-end pose, mission frame) to the graph;
  // searches it for closures and solves when enough were found. Returns true
  // when the graph was solved (the poses moved: rebuild the map). Errors
  // (nothing added): kInvalidArgument for a keyframe the map would refuse
  // (ValidateKeyframe) or a (robot, seq) already added.
  Result<bool> Add(int robot, const Keyframe& keyframe);
  // Solves the graph with every keyframe added (the final optimisation).
  PoseGraphSummary Optimize();

  int num_keyframes() const { return closure_.num_keyframes(); }
  // `keyframe`'s pose corrected by its robot's nearest keyframe in the graph
  // (its own optimised pose if it is in it); the front-end pose for a robot
  // without one.
  Pose2 Corrected(int robot, const Keyframe& keyframe) const;
  // Every keyframe in the graph, in (robot, seq) order.
  std::vector<OptimizedPose> Trajectories() const;
  // A new map of every keyframe in the graph at its optimised pose, inserted
  // in arrival order, stamped with its mission time; swap it into the live
  // map with GlobalMap::Replace.
  GlobalMap BuildMap() const;

  FleetGraphStats stats() const;
  const LoopClosure& closure() const { return closure_; }

 private:
  void Solved();

  FleetGraphMapOptions options_;
  LoopClosure closure_;  // Node k: the k-th keyframe added (its scan builds the map).
  std::map<int, std::map<uint32_t, int>> nodes_;  // Per robot: seq -> node.
  double newest_t_ = 0.0;                         // Mission time of the newest keyframe.
  FleetGraphStats stats_;  // The solve figures; the rest is read from closure_.
};

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_FLEET_GRAPH_MAP_H_
