#include "robot/node/fleet_map.h"

#include <cmath>
#include <cstdio>

#include "shared/mapping/grid_tiles.h"

namespace cartomatic::node {

FleetMap::FleetMap(int own_robot, double resolution) : own_(own_robot), resolution_(resolution) {
  CARTO_CHECK(resolution > 0.0);
}

Status FleetMap::Update(int robot, const MapTile& tile) {
  // Resolutions travel as float on the wire (0.1f != 0.1): compare to float precision.
  if (std::abs(tile.resolution - resolution_) > 1e-5 * resolution_) {
    char message[160];
    std::snprintf(message, sizeof(message),
                  "map tile (%d, %d) of robot %d: resolution %.4f m, this fleet map holds %.4f m",
                  tile.key.tx, tile.key.ty, robot, tile.resolution, resolution_);
    return InvalidArgumentError(message);
  }
  MapTile& stored = tiles_[robot][{tile.key.tx, tile.key.ty}];
  if (stored.version != 0 && tile.version <= stored.version) return Status::Ok();
  stored = tile;
  return Status::Ok();
}

Grid2D<uint8_t> FleetMap::Merge() const {
  std::vector<TileKey> keys;
  for (const auto& [robot, tiles] : tiles_) {
    for (const auto& [key, tile] : tiles) keys.push_back(tile.key);
  }
  Grid2D<uint8_t> merged(mapping::MosaicLimits(keys, resolution_), kUnknownCell);
  // Peers by highest occupancy, then the own known cells over them: the same
  // whatever order the peers come in.
  for (const auto& [robot, tiles] : tiles_) {
    if (robot == own_) continue;
    for (const auto& [key, tile] : tiles) {
      mapping::MergeTile(tile, mapping::TileMerge::kMaxOccupancy, &merged);
    }
  }
  if (auto it = tiles_.find(own_); it != tiles_.end()) {
    for (const auto& [key, tile] : it->second) {
      mapping::MergeTile(tile, mapping::TileMerge::kReplace, &merged);
    }
  }
  return merged;
}

int FleetMap::TileCount(int robot) const {
  auto it = tiles_.find(robot);
  return it == tiles_.end() ? 0 : static_cast<int>(it->second.size());
}

std::vector<MapTile> FleetMap::Tiles(int robot) const {
  std::vector<MapTile> out;
  if (auto it = tiles_.find(robot); it != tiles_.end()) {
    for (const auto& [key, tile] : it->second) out.push_back(tile);
  }
  return out;
}

std::vector<int> FleetMap::Robots() const {
  std::vector<int> out;
  for (const auto& [robot, tiles] : tiles_) out.push_back(robot);
  return out;
}

}  // namespace cartomatic::node
