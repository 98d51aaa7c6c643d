#include "robot/exploration/hungarian_allocator.h"

#include <algorithm>
#include <limits>
#include <string>

namespace cartomatic::exploration {
namespace {

// Cost of an unreachable pair: larger than any sum of real path costs, so the
// solver uses one only when a row has no finite column left (then the pair is
// dropped afterwards).
constexpr double kUnreachableCost = 1e12;

}  // namespace

std::vector<int> MinCostAssignment(const CostMatrix& c, const std::vector<int>& rows) {
  const int n = static_cast<int>(rows.size());
  const int m = c.frontiers();
  std::vector<int> result(n, -1);
  if (n == 0 || m == 0) return result;
  // The augmenting-path method needs rows <= columns: with more rows, pad the
  // columns with dummies of cost 0 (a row matched to a dummy gets -1).
  const int cols = std::max(n, m);
  auto cost = [&](int r, int j) -> double {
    if (j >= m) return 0.0;
    const float v = c.at(rows[r], j);
    return v == CostMatrix::kInfinity ? kUnreachableCost : static_cast<double>(v);
  };
  // 1-based arrays; column 0 is the virtual start of each augmenting path.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(cols + 1, 0.0);
  std::vector<int> match(cols + 1, 0), way(cols + 1, 0);  // match[j]: row on column j.
  std::vector<double> min_slack(cols + 1);
  std::vector<char> used(cols + 1);
  for (int r = 1; r <= n; ++r) {
    match[0] = r;
    int j0 = 0;
    std::fill(min_slack.begin(), min_slack.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {  // Dijkstra on reduced costs until a free column is reached.
      used[j0] = 1;
      const int r0 = match[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= cols; ++j) {
        if (used[j]) continue;
        const double slack = cost(r0 - 1, j - 1) - u[r0] - v[j];
        if (slack < min_slack[j]) {
          min_slack[j] = slack;
          way[j] = j0;
        }
        if (min_slack[j] < delta) {
          delta = min_slack[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= cols; ++j) {
        if (used[j]) {
          u[match[j]] += delta;
          v[j] -= delta;
        } else {
          min_slack[j] -= delta;
        }
      }
      j0 = j1;
    } while (match[j0] != 0);
    do {  // Flip the augmenting path.
      const int j1 = way[j0];
      match[j0] = match[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= m; ++j) {
    if (match[j] == 0) continue;
    const int r = match[j] - 1;
    if (c.at(rows[r], j - 1) != CostMatrix::kInfinity) result[r] = j - 1;
  }
  return result;
}

Result<Assignment> AssignHungarian(const CostMatrix& c, int own,
                                   std::span<const Frontier> frontiers) {
  CARTO_CHECK(c.frontiers() == static_cast<int>(frontiers.size()));
  CARTO_CHECK(own >= 0 && own < c.robots());
  // Robots that reach some frontier take part; the others never get one.
  std::vector<int> pending;
  for (int k = 0; k < c.robots(); ++k) {
    for (int j = 0; j < c.frontiers(); ++j) {
      if (c.at(k, j) != CostMatrix::kInfinity) {
        pending.push_back(k);
        break;
      }
    }
  }
  const bool own_takes_part = std::find(pending.begin(), pending.end(), own) != pending.end();
  while (own_takes_part && !pending.empty()) {
    const std::vector<int> columns = MinCostAssignment(c, pending);
    std::vector<int> left;
    for (size_t r = 0; r < pending.size(); ++r) {
      const int j = columns[r];
      if (j < 0) {
        left.push_back(pending[r]);
        continue;
      }
      if (pending[r] == own) {
        return Assignment{j, frontiers[j].target, c.at(own, j), Rank(c, own, j)};
      }
    }
    if (left.size() == pending.size()) break;  // No progress: cannot happen, be safe.
    pending = std::move(left);
  }
  return NotFoundError("no frontier reachable by robot " + std::to_string(own) + " among " +
                       std::to_string(frontiers.size()));
}

Result<Assignment> HungarianAllocator::Allocate(const AllocationInput& input) const {
  CARTO_RETURN_IF_ERROR(ValidateAllocationInput(input));
  if (input.costs != nullptr) return AssignHungarian(*input.costs, input.own, input.frontiers);
  const CostMatrix c = CostsFromRobotWavefronts(input.passable, input.robot_cells, input.frontiers);
  return AssignHungarian(c, input.own, input.frontiers);
}

}  // namespace cartomatic::exploration
