#include "robot/exploration/frontier_blacklist.h"

#include <algorithm>

namespace cartomatic::exploration {

void FrontierBlacklist::Add(const Eigen::Vector2d& point, Time now) {
  // A place that fails again stays out twice as long each time (up to 32 x):
  // frontiers that cannot be reached or seen from anywhere would otherwise be
  // retried every `duration` for the rest of the mission.
  const double r2 = options_.radius * options_.radius;
  for (Entry& e : entries_) {
    if ((e.point - point).squaredNorm() > r2) continue;
    e.strikes = std::min(e.strikes + 1, 5);
    e.point = point;
    e.expires = std::max(e.expires, now + options_.duration * (1 << e.strikes));
    return;
  }
  entries_.push_back(Entry{point, now + options_.duration, 0});
}

bool FrontierBlacklist::Contains(const Eigen::Vector2d& point, Time now) const {
  const double r2 = options_.radius * options_.radius;
  return std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) {
    return e.expires > now && (e.point - point).squaredNorm() <= r2;
  });
}

std::vector<Frontier> FrontierBlacklist::Filter(std::span<const Frontier> frontiers,
                                                const MapLimits& limits, Time now) const {
  std::vector<Frontier> kept;
  for (const Frontier& f : frontiers) {
    if (!Contains(limits.CellCenter(f.target), now)) kept.push_back(f);
  }
  return kept;
}

int FrontierBlacklist::size(Time now) const {
  return static_cast<int>(std::count_if(entries_.begin(), entries_.end(),
                                        [now](const Entry& e) { return e.expires > now; }));
}

}  // namespace cartomatic::exploration
