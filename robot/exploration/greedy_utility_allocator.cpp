#include "robot/exploration/greedy_utility_allocator.h"

#include <limits>
#include <string>
#include <vector>

namespace cartomatic::exploration {

Result<Assignment> AssignGreedyUtility(const CostMatrix& c, int own,
                                       std::span<const Frontier> frontiers, const MapLimits& limits,
                                       const GreedyUtilityOptions& options) {
  CARTO_CHECK(c.frontiers() == static_cast<int>(frontiers.size()));
  const int n = c.robots(), m = c.frontiers();
  std::vector<Eigen::Vector2d> targets;
  targets.reserve(m);
  for (const Frontier& f : frontiers) targets.push_back(limits.CellCenter(f.target));
  std::vector<double> utility(m, 1.0);
  std::vector<bool> assigned(n, false);
  // Burgard et al. 2005: at most n rounds of the best (robot, frontier) pair.
  for (int round = 0; round < n; ++round) {
    int best_k = -1, best_j = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      if (assigned[k]) continue;
      for (int j = 0; j < m; ++j) {
        const float cost = c.at(k, j);
        if (cost == CostMatrix::kInfinity) continue;
        const double score = utility[j] - options.beta * cost;
        if (score > best_score) {
          best_score = score;
          best_k = k;
          best_j = j;
        }
      }
    }
    if (best_k < 0) break;  // No unassigned robot reaches any frontier.
    if (best_k == own) {
      return Assignment{best_j, frontiers[best_j].target, c.at(own, best_j), Rank(c, own, best_j)};
    }
    assigned[best_k] = true;
    // What a robot at F_best will probably see is worth less to the others.
    for (int j = 0; j < m; ++j) {
      const double d = (targets[j] - targets[best_j]).norm();
      if (d < options.visibility_range) utility[j] -= 1.0 - d / options.visibility_range;
    }
  }
  return NotFoundError("no frontier reachable by robot " + std::to_string(own) + " among " +
                       std::to_string(frontiers.size()));
}

Result<Assignment> GreedyUtilityAllocator::Allocate(const AllocationInput& input) const {
  CARTO_RETURN_IF_ERROR(ValidateAllocationInput(input));
  if (input.costs != nullptr) {
    return AssignGreedyUtility(*input.costs, input.own, input.frontiers, input.passable.limits(),
                               options_);
  }
  const CostMatrix c = CostsFromRobotWavefronts(input.passable, input.robot_cells, input.frontiers);
  return AssignGreedyUtility(c, input.own, input.frontiers, input.passable.limits(), options_);
}

}  // namespace cartomatic::exploration
