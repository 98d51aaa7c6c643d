// Greedy utility allocation (Burgard, Moors, Stachniss & Schneider 2005,
// "Coordinated multi-robot exploration", IEEE T-RO, the paper's ref. [4]):
// every frontier starts with utility U_j = 1; repeatedly the unassigned
// robot-frontier pair with the best U_j - beta * C_kj is assigned, and every
// frontier j' loses P(|F_j F_j'|) of its utility, P(d) = 1 - d / range within
// the visibility range (what the robot at F_j will probably see), 0 beyond.
// Each robot runs it for the whole team and keeps its own assignment. O(n^2 m)
// given C (the paper's complexity argument for MinPos).
#ifndef CARTOMATIC_ROBOT_EXPLORATION_GREEDY_UTILITY_ALLOCATOR_H_
#define CARTOMATIC_ROBOT_EXPLORATION_GREEDY_UTILITY_ALLOCATOR_H_

#include "robot/exploration/allocator.h"
#include "shared/core/map_limits.h"

namespace cartomatic::exploration {

// Greedy rounds on a full, exact matrix (CostsFromRobotWavefronts) until `own`
// is assigned. Ties: the lower robot index, then the lower frontier index.
// Distances between frontiers are between their targets' centres in `limits`.
// kNotFound if `own` reaches no frontier.
// REQUIRES: c.frontiers() == frontiers.size().
Result<Assignment> AssignGreedyUtility(const CostMatrix& c, int own,
                                       std::span<const Frontier> frontiers, const MapLimits& limits,
                                       const GreedyUtilityOptions& options);

class GreedyUtilityAllocator final : public FrontierAllocator {
 public:
  explicit GreedyUtilityAllocator(const GreedyUtilityOptions& options = {}) : options_(options) {}
  std::string_view name() const override { return "greedy"; }
  Result<Assignment> Allocate(const AllocationInput& input) const override;

 private:
  GreedyUtilityOptions options_;
};

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_GREEDY_UTILITY_ALLOCATOR_H_
