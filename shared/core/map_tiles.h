// Map tiles: the unit in which maps travel (DDS MapTile) and are stored (SQLite
// map_tiles). Tiles are kTileSize x kTileSize cells, addressed in a global tile
// frame anchored at the mission-frame origin, so grids that grow keep their
// tile keys. Each tile carries a version that increases on every change.
// Extraction from grids and mosaics of tiles: shared/mapping/grid_tiles.h.
#ifndef CARTOMATIC_SHARED_CORE_MAP_TILES_H_
#define CARTOMATIC_SHARED_CORE_MAP_TILES_H_

#include <array>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/time.h"

namespace cartomatic {

inline constexpr int kTileSize = 64;
inline constexpr int kTileCells = kTileSize * kTileSize;

// Wire/storage encoding of one cell: 0..100 = occupancy probability in percent,
// kUnknownCell = never observed (same idea as ROS OccupancyGrid's -1).
inline constexpr uint8_t kUnknownCell = 255;

struct TileKey {
  int tx = 0;
  int ty = 0;
  bool operator==(const TileKey& o) const { return tx == o.tx && ty == o.ty; }
};

struct TileKeyHash {
  size_t operator()(const TileKey& k) const {
    return std::hash<int64_t>()((int64_t{k.tx} << 32) ^ static_cast<uint32_t>(k.ty));
  }
};

struct MapTile {
  TileKey key;
  int level = 0;         // 0 = full resolution, n = sub-sampled by 2^n.
  uint64_t version = 0;  // Increases on every change of the tile.
  double resolution = 0.05;
  Time stamp{};  // Issue 17 §3: when it was published (mission clock); 0 = not set.
  // Row-major, row 0 at the tile's lowest y; kUnknownCell where unobserved.
  std::array<uint8_t, kTileCells> cells{};
};

// Global cell index of a grid's cell (0, 0), given that grids align their
// origin to whole cells of the mission frame. REQUIRES: origin is a multiple of
// the resolution (CHECKed to 1e-6 of a cell).
CellIndex GlobalCellOffset(const MapLimits& limits);

// Tile containing a global cell index.
inline TileKey TileOfGlobalCell(const CellIndex& g) {
  auto floor_div = [](int a) {
    return a >= 0 ? a / kTileSize : -((-a + kTileSize - 1) / kTileSize);
  };
  return TileKey{floor_div(g.x()), floor_div(g.y())};
}

// Which tiles changed since they were last taken, and their versions.
// Not thread-safe; owned by whoever owns the grid.
class TileTracker {
 public:
  // Marks the tile of a global cell as changed (cheap: called per cell update).
  void MarkDirty(const TileKey& key);
  // The tiles changed since the last call, with their versions bumped once each.
  std::vector<TileKey> TakeDirty();
  uint64_t version(const TileKey& key) const;
  size_t num_tiles() const { return versions_.size(); }

 private:
  struct Entry {
    uint64_t version = 0;
    bool dirty = false;
  };
  std::unordered_map<TileKey, Entry, TileKeyHash> versions_;
  std::vector<TileKey> dirty_;
  TileKey last_key_{INT32_MIN, INT32_MIN};  // Fast path for runs of cells in one tile.
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_MAP_TILES_H_
