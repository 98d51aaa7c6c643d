// The station's pose corrections of a mission (issue 14 §4): per robot, for
// each keyframe of a solved pose graph, the correction optimised *
// front_end^-1, by stamp; a pose at any stamp is moved by the correction of
// its robot's nearest keyframe in time (the rule of StationGraph::
// CorrectedAt, which keeps one of these).
//
// ReplayStoredGraph gives them for a mission the station no longer holds
// live (it restarted since the mission ended): the mission's stored LIDAR
// keyframes, in time order (as Resume feeds a resumed mission's graph),
// through a FleetGraphMap (shared/mapping/fleet_graph_map.h) and one final
// solve — the best poses the station has for it, so that the 3D map of a
// finished mission is placed as before the restart, not at the robots' own
// poses. Pure; a value type.
//
// The gauge (issue 14 §4, measured in docs/benchmarks.md "rgbd4"): a pose
// graph fixes each robot's first node, but those all lie within a few metres
// of each other at the start, so the solved graph as a whole may sit rotated
// and shifted against the mission frame (5-robot hospital mission: 0.24° and
// 4.5 cm, the largest share of the 3D map's error). The robots' front ends
// start at known poses and drift without bias, so FromTrajectories moves the
// solved poses by the 2D rigid transform that best fits them, in least
// squares, to the front-end poses (Umeyama, IEEE TPAMI 13(4) 1991, without
// scale): the graph's shape, the fit's frame. NOT on by default: where the
// front ends drift with a bias (station_graph_test's synthetic drift, a
// real robot's miscalibrated odometry) the fit drags the map with them
// (0.17 m rms there against 0.045 m without). Off (identity) with fewer than
// GaugeAlignment::min_keyframes keyframes; the rotation is left at zero when
// the keyframes spread less than min_spread (rms, m) about their centroid.
#ifndef CARTOMATIC_GCS_SERVER_STATION_POSE_CORRECTIONS_H_
#define CARTOMATIC_GCS_SERVER_STATION_POSE_CORRECTIONS_H_

#include <cstddef>
#include <map>
#include <utility>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/fleet_graph_map.h"

namespace cartomatic::gcs {

struct GaugeAlignment {
  bool enabled = false;
  size_t min_keyframes = 10;
  double min_spread = 2.0;  // m (rms distance from the keyframes' centroid).
};

// The rigid transform G minimising sum |G * optimized - front_end|² over the
// keyframes' positions (identity when `options` says so).
Pose2 FitGauge(const std::vector<mapping::OptimizedPose>& poses,
               const GaugeAlignment& options = {});

class PoseCorrections {
 public:
  PoseCorrections() = default;  // None: every pose as the robot estimated it.
  // From a solved graph's trajectories (any order), with its gauge aligned
  // to the front ends' (FitGauge).
  static PoseCorrections FromTrajectories(const std::vector<mapping::OptimizedPose>& poses,
                                          const GaugeAlignment& gauge = {});
  // The gauge transform applied (identity when none).
  const Pose2& gauge() const { return gauge_; }

  // `front_end` moved by robot `robot`'s nearest correction to `stamp` in
  // time; unchanged for a robot without one.
  Pose2 CorrectedAt(int robot, Time stamp, const Pose2& front_end) const;
  size_t size() const;  // Keyframes with a correction.

 private:
  std::map<int, std::vector<std::pair<Time, Pose2>>> by_robot_;  // Sorted by stamp.
  Pose2 gauge_;
};

struct ReplayedGraph {
  PoseCorrections corrections;
  mapping::FleetGraphStats stats;
  size_t refused = 0;  // Keyframes the graph did not take (invalid, repeats).
};

// `keyframes` (robot, keyframe), any order: sorted by stamp (stable), added
// and solved once.
ReplayedGraph ReplayStoredGraph(const mapping::FleetGraphMapOptions& options,
                                std::vector<std::pair<int, Keyframe>> keyframes,
                                const GaugeAlignment& gauge = {});

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_POSE_CORRECTIONS_H_
