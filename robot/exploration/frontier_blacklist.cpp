#include "robot/exploration/frontier_blacklist.h"

#include <algorithm>

namespace cartomatic::exploration {

void FrontierBlacklist::Add(const Eigen::Vector2d& point, Time now) {
  std::erase_if(entries_, [now](const Entry& e) { return e.expires <= now; });
  entries_.push_back(Entry{point, now + options_.duration});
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
