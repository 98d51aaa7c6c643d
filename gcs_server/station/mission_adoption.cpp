#include "gcs_server/station/mission_adoption.h"

#include <algorithm>

namespace cartomatic::gcs {

void MissionAdoption::OnCommand(const MissionCommand& command, bool known, Time now) {
  const uint32_t id = command.mission_id;
  if (id == 0 || ignored_.count(id) != 0) return;
  if (known) {
    ignored_.insert(id);
    if (pending_ && pending_->mission.id == id) pending_.reset();
    return;
  }
  if (command.kind == MissionCommandKind::kAbort) {
    if (pending_ && pending_->mission.id == id) pending_->mission.aborted = true;
    return;
  }
  if (command.kind != MissionCommandKind::kStart) return;  // stop_robot, ...: not a start.
  // The history holds older missions too: the newest start is the one to adopt.
  if (pending_ && id < pending_->mission.id) return;
  if (!pending_ || pending_->mission.id != id) {
    Pending p;
    p.mission.id = id;
    p.mission.time_limit = command.time_limit;
    p.mission.strategy = command.strategy.value_or("");
    if (command.stamp != Time()) p.mission.started = command.stamp;
    p.first_seen = now;
    pending_ = std::move(p);
  }
  std::vector<int>& robots = pending_->mission.robots;
  if (command.robot == kAllRobots) {
    robots.clear();
    pending_->all_robots = true;
  } else if (!pending_->all_robots &&
             std::find(robots.begin(), robots.end(), command.robot) == robots.end()) {
    robots.insert(std::upper_bound(robots.begin(), robots.end(), command.robot), command.robot);
  }
}

std::optional<AdoptableMission> MissionAdoption::Due(Time now) {
  if (!pending_ || now - pending_->first_seen < options_.settle) return std::nullopt;
  AdoptableMission mission = std::move(pending_->mission);
  pending_.reset();
  ignored_.insert(mission.id);
  return mission;
}

}  // namespace cartomatic::gcs
