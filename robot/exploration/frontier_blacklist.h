// Frontiers a robot failed to reach, kept out of the allocation for a while,
// so exploration neither loops forever on an unreachable frontier nor stops
// early for good: the entry expires and the frontier comes back (the two
// complaints users of explore_lite raise most).
#ifndef CARTOMATIC_ROBOT_EXPLORATION_FRONTIER_BLACKLIST_H_
#define CARTOMATIC_ROBOT_EXPLORATION_FRONTIER_BLACKLIST_H_

#include <Eigen/Core>
#include <chrono>
#include <span>
#include <vector>

#include "robot/exploration/frontiers.h"
#include "shared/core/map_limits.h"
#include "shared/core/time.h"

namespace cartomatic::exploration {

struct FrontierBlacklistOptions {
  Duration duration = std::chrono::seconds(60);  // How long a failed target stays out (first time).
  double radius = 0.5;  // A frontier whose target is this close to a failed one matches (m).
};

// Pure bookkeeping: time is passed in. Not thread-safe; owned by the robot's
// exploration loop.
class FrontierBlacklist {
 public:
  explicit FrontierBlacklist(const FrontierBlacklistOptions& options = {}) : options_(options) {}

  // `point` (world, m): the target the robot failed to reach at `now`. Drops
  // expired entries.
  void Add(const Eigen::Vector2d& point, Time now);

  // True if a live entry lies within options.radius of `point`.
  bool Contains(const Eigen::Vector2d& point, Time now) const;

  // The frontiers whose target (cell centre in `limits`) is not blacklisted.
  std::vector<Frontier> Filter(std::span<const Frontier> frontiers, const MapLimits& limits,
                               Time now) const;

  // Live entries at `now`.
  int size(Time now) const;

 private:
  struct Entry {
    Eigen::Vector2d point;
    Time expires;
    int strikes = 0;  // Times the place was added again; doubles the duration each time.
  };
  FrontierBlacklistOptions options_;
  std::vector<Entry> entries_;
};

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_FRONTIER_BLACKLIST_H_
