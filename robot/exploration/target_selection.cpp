#include "robot/exploration/target_selection.h"

#include <cmath>
#include <string>

namespace cartomatic::exploration {

TargetSelectionSnapshot PrepareTargetSelection(const ExplorationMap& map,
                                               std::span<const CellIndex> robot_cells,
                                               const TargetSelectionOptions& options) {
  const MapLimits& limits = map.passable.limits();
  const int snap_cells = static_cast<int>(std::ceil(options.snap_radius / limits.resolution()));
  TargetSelectionSnapshot snapshot;
  snapshot.robot_wavefront_costs = options.robot_wavefront_costs;
  snapshot.robot_cells.assign(robot_cells.begin(), robot_cells.end());
  for (CellIndex& c : snapshot.robot_cells) {
    if (map.passable.ValueOr(c, 0)) continue;
    // Unsnappable robots keep their blocked cell: the wavefront ignores it.
    if (const std::optional<CellIndex> p = NearestPassable(map.passable, c, snap_cells)) c = *p;
  }
  snapshot.frontiers = DetectFrontiers(map, snapshot.robot_cells, options.frontiers);
  if (options.minpos_pruned_labels > 0 && !snapshot.frontiers.empty()) {
    MinPosPartialCosts partial = PrunedMinPosCosts(
        map.passable, snapshot.robot_cells, snapshot.frontiers, options.minpos_pruned_labels);
    if (partial.ok) {
      snapshot.minpos_passes.push_back(std::move(partial));
      return snapshot;
    }
  }
  if (options.robot_wavefront_costs && options.keep_robot_wavefronts &&
      !snapshot.frontiers.empty()) {
    for (size_t k = 0; k < snapshot.robot_cells.size(); ++k) {
      snapshot.robot_waves.push_back(Wavefront::Propagate(
          map.passable, std::span<const CellIndex>(snapshot.robot_cells).subspan(k, 1)));
    }
    snapshot.costs = CostsFromWavefronts(snapshot.robot_waves, snapshot.frontiers);
  } else if (options.robot_wavefront_costs && !snapshot.frontiers.empty()) {
    snapshot.costs =
        CostsFromRobotWavefronts(map.passable, snapshot.robot_cells, snapshot.frontiers);
  }
  return snapshot;
}

Result<TargetChoice> ChooseTarget(const ExplorationMap& map,
                                  const TargetSelectionSnapshot& snapshot, int own,
                                  const FrontierBlacklist& blacklist, Time now,
                                  const FrontierAllocator& allocator) {
  const int n = static_cast<int>(snapshot.robot_cells.size());
  if (own < 0 || own >= n) {
    return InvalidArgumentError("own robot index " + std::to_string(own) + " outside 0.." +
                                std::to_string(n - 1));
  }
  const MapLimits& limits = map.passable.limits();
  // FrontierBlacklist::Filter, keeping the indices for the cost columns.
  std::vector<Frontier> frontiers;
  std::vector<int> columns;
  for (size_t j = 0; j < snapshot.frontiers.size(); ++j) {
    if (blacklist.Contains(limits.CellCenter(snapshot.frontiers[j].target), now)) continue;
    frontiers.push_back(snapshot.frontiers[j]);
    columns.push_back(static_cast<int>(j));
  }
  const int seen = static_cast<int>(snapshot.frontiers.size());
  const int blacklisted = seen - static_cast<int>(frontiers.size());
  if (frontiers.empty()) {
    return NotFoundError("no frontier for robot " + std::to_string(own) + ": " +
                         std::to_string(seen) + " reachable, " + std::to_string(blacklisted) +
                         " of them blacklisted");
  }

  // The columns of the frontiers left.
  auto restrict = [&](const CostMatrix& all) {
    CostMatrix c(n, static_cast<int>(frontiers.size()));
    for (int k = 0; k < n; ++k) {
      for (size_t j = 0; j < columns.size(); ++j) c.at(k, j) = all.at(k, columns[j]);
    }
    return c;
  };
  std::optional<CostMatrix> costs;
  AllocationInput input{.passable = map.passable,
                        .robot_cells = snapshot.robot_cells,
                        .own = own,
                        .frontiers = frontiers,
                        .costs = nullptr};
  std::optional<Result<Assignment>> decided;
  if (!snapshot.minpos_passes.empty() && allocator.name() == "minpos") {
    // The pruned passes in order of K; the first whose decision is exact.
    std::vector<MinPosPartialCosts>& passes = snapshot.minpos_passes;
    for (size_t p = 0; !decided; ++p) {
      if (p == passes.size()) {
        const int k = 2 * passes.back().labels;
        if (k > 4 || k >= n) break;
        passes.push_back(
            PrunedMinPosCosts(map.passable, snapshot.robot_cells, snapshot.frontiers, k));
      }
      if (!passes[p].ok) continue;
      costs = restrict(passes[p].costs);
      input.costs = &*costs;
      Result<Assignment> a = allocator.Allocate(input);
      if (IsExactMinPosDecision(passes[p], own, a)) decided = std::move(a);
    }
  }
  if (!decided && !snapshot.minpos_passes.empty()) {
    // Another allocator, or a MinPos decision no pass could settle: the full matrix.
    if (!snapshot.full_costs) {
      snapshot.full_costs =
          CostsFromRobotWavefronts(map.passable, snapshot.robot_cells, snapshot.frontiers);
    }
    costs = restrict(*snapshot.full_costs);
  } else if (!decided && snapshot.costs) {
    costs = restrict(*snapshot.costs);
  }
  input.costs = costs ? &*costs : nullptr;
  Result<Assignment> assignment = decided ? std::move(*decided) : allocator.Allocate(input);
  if (!assignment.ok()) {
    if (assignment.status().code() != StatusCode::kNotFound) return assignment.status();
    return NotFoundError(assignment.status().message() + " (" + std::to_string(blacklisted) +
                         " more blacklisted)");
  }
  return TargetChoice{frontiers[assignment->frontier], *assignment, seen};
}

Result<TargetChoice> ChooseTarget(const ExplorationMap& map, std::span<const CellIndex> robot_cells,
                                  int own, const FrontierBlacklist& blacklist, Time now,
                                  const FrontierAllocator& allocator,
                                  const TargetSelectionOptions& options) {
  const int n = static_cast<int>(robot_cells.size());
  if (own < 0 || own >= n) {
    return InvalidArgumentError("own robot index " + std::to_string(own) + " outside 0.." +
                                std::to_string(n - 1));
  }
  return ChooseTarget(map, PrepareTargetSelection(map, robot_cells, options), own, blacklist, now,
                      allocator);
}

}  // namespace cartomatic::exploration
