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

class PoseCorrections {
 public:
  PoseCorrections() = default;  // None: every pose as the robot estimated it.
  // From a solved graph's trajectories (any order).
  static PoseCorrections FromTrajectories(const std::vector<mapping::OptimizedPose>& poses);

  // `front_end` moved by robot `robot`'s nearest correction to `stamp` in
  // time; unchanged for a robot without one.
  Pose2 CorrectedAt(int robot, Time stamp, const Pose2& front_end) const;
  size_t size() const;  // Keyframes with a correction.

 private:
  std::map<int, std::vector<std::pair<Time, Pose2>>> by_robot_;  // Sorted by stamp.
};

struct ReplayedGraph {
  PoseCorrections corrections;
  mapping::FleetGraphStats stats;
  size_t refused = 0;  // Keyframes the graph did not take (invalid, repeats).
};

// `keyframes` (robot, keyframe), any order: sorted by stamp (stable), added
// and solved once.
ReplayedGraph ReplayStoredGraph(const mapping::FleetGraphMapOptions& options,
                                std::vector<std::pair<int, Keyframe>> keyframes);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_POSE_CORRECTIONS_H_
