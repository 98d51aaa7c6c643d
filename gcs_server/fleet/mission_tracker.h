// When a running mission is over, as the ground station decides it: every
// robot taking part has finished (done, aborted, stuck, failed — reported
// after the start — or lost), or the contest's time limit has passed.
#ifndef CARTOMATIC_GCS_SERVER_FLEET_MISSION_TRACKER_H_
#define CARTOMATIC_GCS_SERVER_FLEET_MISSION_TRACKER_H_

#include <optional>
#include <vector>

#include "gcs_server/fleet/fleet_registry.h"

namespace cartomatic::gcs {

struct MissionPlan {
  std::vector<int> robots;                 // Taking part.
  Duration time_limit = Duration::zero();  // Zero = none.
  Time started{};                          // Mission clock when the start command went out.
};

// kAllFinished, kTimeLimit or nullopt (still running) at mission time `now`.
std::optional<MissionEnd> MissionEndReason(const MissionPlan& plan, const FleetRegistry& fleet,
                                           Time now);

// Picks the robots for a start request: the first `count` live robots by id
// (all of them without a count). Empty if fewer are alive than asked.
std::vector<int> ChooseMissionRobots(const FleetRegistry& fleet, std::optional<int> count);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_FLEET_MISSION_TRACKER_H_
