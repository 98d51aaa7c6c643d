#include "shared/mapping/grid_tiles.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <set>
#include <utility>

namespace cartomatic::mapping {
namespace {

int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

Grid2D<uint8_t> SubSample(const Grid2D<uint8_t>& encoded, int factor) {
  CARTO_CHECK(factor >= 1);
  const MapLimits& fine = encoded.limits();
  const int w = (fine.width() + factor - 1) / factor;
  const int h = (fine.height() + factor - 1) / factor;
  Grid2D<uint8_t> coarse(MapLimits(fine.resolution() * factor, fine.origin(), w, h), kUnknownCell);
  for (int j = 0; j < fine.height(); ++j) {
    for (int i = 0; i < fine.width(); ++i) {
      const uint8_t v = encoded.at(i, j);
      if (v == kUnknownCell) continue;
      uint8_t& out = coarse.at(i / factor, j / factor);
      out = (out == kUnknownCell) ? v : std::max(out, v);
    }
  }
  return coarse;
}

MapTile ExtractTileAtLevel(const OccupancyGrid& grid, const TileKey& key, int level) {
  CARTO_CHECK(level >= 0 && level <= 6);
  const int f = 1 << level;
  const MapLimits& limits = grid.limits();
  const CellIndex offset = GlobalCellOffset(limits);
  CARTO_CHECK(FloorDiv(offset.x(), f) * f == offset.x() &&
              FloorDiv(offset.y(), f) * f == offset.y());
  MapTile tile;
  tile.key = key;
  tile.level = level;
  tile.resolution = limits.resolution() * f;
  tile.cells.fill(kUnknownCell);
  // Grid index of the tile's first fine cell.
  const int fi0 = key.tx * kTileSize * f - offset.x();
  const int fj0 = key.ty * kTileSize * f - offset.y();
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
  return tile;
}

std::vector<MapTile> ExtractChangedTilesAtLevel(const OccupancyGrid& grid,
                                                std::span<const TileKey> changed, int level) {
  CARTO_CHECK(level >= 0 && level <= 6);
  const int f = 1 << level;
  std::set<std::pair<int, int>> coarse;
  for (const TileKey& k : changed) coarse.insert({FloorDiv(k.tx, f), FloorDiv(k.ty, f)});
  std::vector<MapTile> out;
  out.reserve(coarse.size());
  for (const auto& [ctx, cty] : coarse) {
    MapTile tile = ExtractTileAtLevel(grid, TileKey{ctx, cty}, level);
    for (int dy = 0; dy < f; ++dy) {
      for (int dx = 0; dx < f; ++dx) {
        tile.version += grid.tiles().version(TileKey{ctx * f + dx, cty * f + dy});
      }
    }
    out.push_back(tile);
  }
  return out;
}

MapLimits MosaicLimits(std::span<const TileKey> keys, double resolution) {
  if (keys.empty()) return MapLimits(resolution, Eigen::Vector2d::Zero(), 0, 0);
  int tx0 = INT_MAX, ty0 = INT_MAX, tx1 = INT_MIN, ty1 = INT_MIN;
  for (const TileKey& k : keys) {
    tx0 = std::min(tx0, k.tx);
    ty0 = std::min(ty0, k.ty);
    tx1 = std::max(tx1, k.tx);
    ty1 = std::max(ty1, k.ty);
  }
  const double tile_m = resolution * kTileSize;
  return MapLimits(resolution, Eigen::Vector2d(tx0 * tile_m, ty0 * tile_m),
                   (tx1 - tx0 + 1) * kTileSize, (ty1 - ty0 + 1) * kTileSize);
}

void MergeTile(const MapTile& tile, TileMerge merge, Grid2D<uint8_t>* mosaic) {
  const CellIndex offset = GlobalCellOffset(mosaic->limits());
  const int i0 = tile.key.tx * kTileSize - offset.x();
  const int j0 = tile.key.ty * kTileSize - offset.y();
  for (int r = 0; r < kTileSize; ++r) {
    const int j = j0 + r;
    if (j < 0 || j >= mosaic->height()) continue;
    for (int c = 0; c < kTileSize; ++c) {
      const int i = i0 + c;
      if (i < 0 || i >= mosaic->width()) continue;
      const uint8_t v = tile.cells[r * kTileSize + c];
      if (v == kUnknownCell) continue;
      uint8_t& m = mosaic->at(i, j);
      if (merge == TileMerge::kReplace || m == kUnknownCell || v > m) m = v;
    }
  }
}

Grid2D<uint8_t> MosaicTiles(std::span<const MapTile> tiles, double resolution, TileMerge merge) {
  std::vector<TileKey> keys;
  keys.reserve(tiles.size());
  for (const MapTile& t : tiles) keys.push_back(t.key);
  Grid2D<uint8_t> mosaic(MosaicLimits(keys, resolution), kUnknownCell);
  for (const MapTile& t : tiles) MergeTile(t, merge, &mosaic);
  return mosaic;
}

}  // namespace cartomatic::mapping
