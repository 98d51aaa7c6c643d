#include "robot/node/fleet_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace cartomatic::node {
namespace {

int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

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
  Stored& s = tiles_[robot][{tile.key.tx, tile.key.ty}];
  if (s.version != 0 && tile.version <= s.version) return Status::Ok();
  s.version = tile.version;
  s.cells = tile.cells;
  return Status::Ok();
}

Grid2D<uint8_t> FleetMap::Merge() const {
  int tx0 = INT32_MAX, ty0 = INT32_MAX, tx1 = INT32_MIN, ty1 = INT32_MIN;
  for (const auto& [robot, tiles] : tiles_) {
    for (const auto& [key, stored] : tiles) {
      tx0 = std::min(tx0, key.first);
      ty0 = std::min(ty0, key.second);
      tx1 = std::max(tx1, key.first);
      ty1 = std::max(ty1, key.second);
    }
  }
  if (tx0 > tx1)
    return Grid2D<uint8_t>(MapLimits(resolution_, Eigen::Vector2d::Zero(), 0, 0), kUnknownCell);
  const double tile_m = resolution_ * kTileSize;
  const MapLimits limits(resolution_, Eigen::Vector2d(tx0 * tile_m, ty0 * tile_m),
                         (tx1 - tx0 + 1) * kTileSize, (ty1 - ty0 + 1) * kTileSize);
  Grid2D<uint8_t> merged(limits, kUnknownCell);
  Grid2D<uint8_t> own_known(limits, 0);
  auto blit = [&](const Key& key, const Stored& s, bool own) {
    const int i0 = (key.first - tx0) * kTileSize;
    const int j0 = (key.second - ty0) * kTileSize;
    for (int r = 0; r < kTileSize; ++r) {
      for (int c = 0; c < kTileSize; ++c) {
        const uint8_t v = s.cells[r * kTileSize + c];
        if (v == kUnknownCell) continue;
        const CellIndex cell(i0 + c, j0 + r);
        uint8_t& m = merged.at(cell);
        if (own) {
          m = v;
          own_known.at(cell) = 1;
        } else if (!own_known.at(cell) && (m == kUnknownCell || v > m)) {
          m = v;
        }
      }
    }
  };
  if (auto it = tiles_.find(own_); it != tiles_.end()) {
    for (const auto& [key, s] : it->second) blit(key, s, true);
  }
  for (const auto& [robot, tiles] : tiles_) {
    if (robot == own_) continue;
    for (const auto& [key, s] : tiles) blit(key, s, false);
  }
  return merged;
}

int FleetMap::TileCount(int robot) const {
  auto it = tiles_.find(robot);
  return it == tiles_.end() ? 0 : static_cast<int>(it->second.size());
}

std::vector<int> FleetMap::Robots() const {
  std::vector<int> out;
  for (const auto& [robot, tiles] : tiles_) out.push_back(robot);
  return out;
}

std::vector<MapTile> ExtractLevelTiles(const OccupancyGrid& grid, const std::vector<TileKey>& dirty,
                                       int level) {
  CARTO_CHECK(level >= 0 && level <= 6);
  const int f = 1 << level;
  const MapLimits& limits = grid.limits();
  const CellIndex offset = GlobalCellOffset(limits);
  CARTO_CHECK(FloorDiv(offset.x(), f) * f == offset.x() &&
              FloorDiv(offset.y(), f) * f == offset.y());
  std::set<std::pair<int, int>> coarse;
  for (const TileKey& k : dirty) coarse.insert({FloorDiv(k.tx, f), FloorDiv(k.ty, f)});

  std::vector<MapTile> out;
  out.reserve(coarse.size());
  for (const auto& [ctx, cty] : coarse) {
    MapTile tile;
    tile.key = TileKey{ctx, cty};
    tile.level = level;
    tile.resolution = limits.resolution() * f;
    tile.cells.fill(kUnknownCell);
    for (int dy = 0; dy < f; ++dy) {
      for (int dx = 0; dx < f; ++dx) {
        tile.version += grid.tiles().version(TileKey{ctx * f + dx, cty * f + dy});
      }
    }
    // Fine cell (grid index) of the tile's first fine cell.
    const int fi0 = ctx * kTileSize * f - offset.x();
    const int fj0 = cty * kTileSize * f - offset.y();
    for (int r = 0; r < kTileSize; ++r) {
      for (int c = 0; c < kTileSize; ++c) {
        int best = -1;
        for (int dy = 0; dy < f; ++dy) {
          const int j = fj0 + r * f + dy;
          if (j < 0 || j >= limits.height()) continue;
          for (int dx = 0; dx < f; ++dx) {
            const int i = fi0 + c * f + dx;
            if (i < 0 || i >= limits.width()) continue;
            const CellIndex cell(i, j);
            if (!grid.IsKnown(cell)) continue;
            best = std::max(best, static_cast<int>(std::lround(100.0 * grid.Probability(cell))));
          }
        }
        if (best >= 0) tile.cells[r * kTileSize + c] = static_cast<uint8_t>(best);
      }
    }
    out.push_back(tile);
  }
  return out;
}

}  // namespace cartomatic::node
