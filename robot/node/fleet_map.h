// The map a robot explores with: its own sub-sampled map plus the tiles the
// other robots broadcast (paper §V: "each robot broadcasts ... a sub-sampled
// map"). All robots map in one mission frame, fixed by their known start poses,
// so tiles with the same key cover the same ground and merge cell by cell
// (shared/mapping/grid_tiles.h; the own tiles come from the SLAM grid through
// mapping::ExtractChangedTilesAtLevel).
#ifndef CARTOMATIC_ROBOT_NODE_FLEET_MAP_H_
#define CARTOMATIC_ROBOT_NODE_FLEET_MAP_H_

#include <map>
#include <utility>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"
#include "shared/core/status.h"

namespace cartomatic::node {

// Tiles of the fleet at one level (one resolution), own and peers'.
// Merge rule: where the own map knows a cell, it wins (it is the map this
// robot localises in and has seen most recently); elsewhere the highest
// occupancy among the peers that know it, so that a thin wall seen by one robot
// survives (the same rule as SubSample).
// Not thread-safe; owned by the node's thread.
class FleetMap {
 public:
  // REQUIRES: resolution > 0 (the resolution of every tile stored).
  FleetMap(int own_robot, double resolution);

  // Stores a tile of `robot` (the own robot included). A version not newer than
  // the stored one is ignored (DDS may redeliver). Error when the tile's
  // resolution is not this map's.
  Status Update(int robot, const MapTile& tile);

  // The merged map covering every stored tile; empty (0 x 0) without tiles.
  Grid2D<uint8_t> Merge() const;

  // Tiles stored for a robot.
  int TileCount(int robot) const;
  std::vector<int> Robots() const;
  // The stored tiles of `robot` (none for an unknown one).
  std::vector<MapTile> Tiles(int robot) const;
  double resolution() const { return resolution_; }

 private:
  using Key = std::pair<int, int>;  // (tx, ty)
  int own_;
  double resolution_;
  std::map<int, std::map<Key, MapTile>> tiles_;  // robot -> tiles
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_FLEET_MAP_H_
