#include "gcs_server/fleet/mission_tracker.h"

namespace cartomatic::gcs {

std::optional<std::string> MissionEndReason(const MissionPlan& plan, const FleetRegistry& fleet,
                                            double now_t) {
  if (plan.time_limit_s > 0.0 && now_t - plan.started_t >= plan.time_limit_s) {
    return std::string("time_limit");
  }
  if (plan.robots.empty()) return std::nullopt;
  for (int id : plan.robots) {
    auto it = fleet.robots().find(id);
    if (it == fleet.robots().end()) return std::nullopt;
    const RobotEntry& entry = it->second;
    if (!entry.alive) continue;
    // A final mode reported before the start is the previous mission's.
    if (!IsFinal(entry.last.mode) || entry.last.t <= plan.started_t) return std::nullopt;
  }
  return std::string("all_finished");
}

std::vector<int> ChooseMissionRobots(const FleetRegistry& fleet, std::optional<int> count) {
  std::vector<int> alive = fleet.AliveRobots();
  if (!count) return alive;
  if (static_cast<int>(alive.size()) < *count) return {};
  alive.resize(static_cast<size_t>(*count));
  return alive;
}

}  // namespace cartomatic::gcs
