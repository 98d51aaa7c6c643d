#include "gcs_server/station/station_clock.h"

#include <algorithm>

namespace cartomatic::gcs {

Time MissionClock::Observe(int robot, Time stamp) {
  Time& mine = latest_[robot];
  mine = std::max(mine, stamp);
  if (stamp <= now_ + options_.max_lead || latest_.size() == 1) {
    now_ = std::max(now_, stamp);
    return now_;
  }
  // A jump: as far as the newest stamp of another robot goes.
  Time others = now_;
  for (const auto& [id, t] : latest_) {
    if (id != robot) others = std::max(others, t);
  }
  now_ = std::max(now_, std::min(stamp, others));
  if (stamp > now_ + options_.max_lead) {
    ++refused_;
    suspect_since_.try_emplace(robot, generation_);
  }
  return now_;
}

std::vector<MissionClock::Refusal> MissionClock::TakeNewRefusals() {
  std::vector<Refusal> out;
  for (auto it = suspect_since_.begin(); it != suspect_since_.end();) {
    const auto [robot, since] = *it;
    const Time latest = latest_[robot];
    if (latest <= now_ + options_.max_lead) {
      it = suspect_since_.erase(it);  // Corroborated since (a pause of the fleet).
      continue;
    }
    if (since < generation_ && !reported_[robot]) {
      reported_[robot] = true;
      out.push_back({robot, latest - now_});
    }
    ++it;
  }
  ++generation_;
  return out;
}

}  // namespace cartomatic::gcs
