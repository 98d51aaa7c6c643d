#include "robot/node/path_staging.h"

#include "robot/exploration/frontiers.h"
#include "shared/core/wavefront.h"

namespace cartomatic::node {

PathStage StagePath(const Grid2D<uint8_t>& passable, const Eigen::Vector2d& start,
                    const Eigen::Vector2d& goal, double stage_distance) {
  PathStage stage;
  if ((goal - start).norm() < 1.2 * stage_distance) return stage;
  const MapLimits& limits = passable.limits();
  const std::optional<CellIndex> from =
      exploration::NearestPassable(passable, limits.WorldToCell(start), 3);
  const std::optional<CellIndex> to =
      exploration::NearestPassable(passable, limits.WorldToCell(goal), 3);
  if (!from || !to) return stage;
  const CellIndex sources[] = {*to};
  const Wavefront wave = Wavefront::Propagate(passable, sources, {}, *from);
  const float total = wave.Distance(*from);
  if (total == Wavefront::kUnreached) {
    stage.no_path = true;
    return stage;
  }
  stage.path_distance = total;
  if (total < 1.2 * stage_distance) return stage;
  // Descend the distance field from the start until stage_distance is covered.
  CellIndex c = *from;
  while (total - wave.Distance(c) < stage_distance) {
    CellIndex best = c;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const CellIndex n(c.x() + di, c.y() + dj);
        if (wave.Distance(n) < wave.Distance(best)) best = n;
      }
    }
    if ((best == c).all()) break;  // No lower neighbour: cannot happen in an exact field.
    c = best;
  }
  stage.waypoint = limits.CellCenter(c);
  return stage;
}

std::optional<Eigen::Vector2d> StageWaypoint(const Grid2D<uint8_t>& passable,
                                             const Eigen::Vector2d& start,
                                             const Eigen::Vector2d& goal, double stage_distance) {
  return StagePath(passable, start, goal, stage_distance).waypoint;
}

}  // namespace cartomatic::node
