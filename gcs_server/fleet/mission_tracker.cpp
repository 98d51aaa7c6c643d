#include "gcs_server/fleet/mission_tracker.h"

namespace cartomatic::gcs {

std::optional<MissionEnd> MissionEndReason(const MissionPlan& plan, const FleetRegistry& fleet,
                                           Time now) {
  if (plan.time_limit > Duration::zero() && now - plan.started >= plan.time_limit) {
    return MissionEnd::kTimeLimit;
  }
  if (plan.robots.empty()) return std::nullopt;
  for (int id : plan.robots) {
    auto it = fleet.robots().find(id);
    if (it == fleet.robots().end()) return std::nullopt;
    const RobotEntry& entry = it->second;
    if (!entry.alive) continue;
    // A final mode reported before the start is the previous mission's.
    if (!IsFinal(entry.last.mode) || entry.last.stamp <= plan.started) return std::nullopt;
  }
  return MissionEnd::kAllFinished;
}

std::vector<int> ChooseMissionRobots(const FleetRegistry& fleet, std::optional<int> count) {
  std::vector<int> alive = fleet.AliveRobots();
  if (!count) return alive;
  if (static_cast<int>(alive.size()) < *count) return {};
  alive.resize(static_cast<size_t>(*count));
  return alive;
}

}  // namespace cartomatic::gcs
