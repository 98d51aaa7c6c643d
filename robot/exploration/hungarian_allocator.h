// Optimal assignment baseline (issue 17 §7): the robot-frontier assignment of
// least total path cost, by the Hungarian method (Kuhn 1955, "The Hungarian
// method for the assignment problem", Naval Research Logistics Quarterly 2;
// Munkres 1957), in the O(n^2 m) shortest-augmenting-path form with row and
// column potentials (Jonker & Volgenant 1987 describe the same dual).
//
// Each robot solves the problem for the whole team on the shared cost matrix
// and keeps its own row's frontier, as the greedy strategy does. With more
// robots than frontiers, the robots left over after one optimal round are
// assigned in further rounds over all frontiers again, so every robot that
// reaches a frontier gets one. Unreachable pairs (C = +inf) are never chosen.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_HUNGARIAN_ALLOCATOR_H_
#define CARTOMATIC_ROBOT_EXPLORATION_HUNGARIAN_ALLOCATOR_H_

#include <vector>

#include "robot/exploration/allocator.h"

namespace cartomatic::exploration {

// Minimum-cost assignment of the given rows to distinct columns of c
// (rows.size() <= number of usable columns is not required): returns, per
// entry of `rows`, the column assigned or -1 (no reachable column left).
// Pairs with C = +inf are never assigned. Deterministic.
std::vector<int> MinCostAssignment(const CostMatrix& c, const std::vector<int>& rows);

// The own robot's frontier in the rounds described above. kNotFound if `own`
// reaches no frontier. REQUIRES: c.frontiers() == frontiers.size().
Result<Assignment> AssignHungarian(const CostMatrix& c, int own,
                                   std::span<const Frontier> frontiers);

class HungarianAllocator final : public FrontierAllocator {
 public:
  std::string_view name() const override { return "hungarian"; }
  Result<Assignment> Allocate(const AllocationInput& input) const override;
};

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_HUNGARIAN_ALLOCATOR_H_
