// Grid <-> tiles at a level: how maps are cut into the tiles that travel (DDS
// MapTile) and are stored (the station's tile rows), and how tiles are put
// back together into one grid. Used by the robots' fleet map (robot/node) and
// by the station (global_map.h, downloads).
//
// A level-n tile has kTileSize x kTileSize cells of resolution * 2^n: the
// paper's "sub-sampled map" that robots broadcast (§V). Each coarse cell takes
// the highest occupancy among the known fine cells it covers, so that thin
// walls survive, and is unknown if none is known (SubSample).
#ifndef CARTOMATIC_SHARED_MAPPING_GRID_TILES_H_
#define CARTOMATIC_SHARED_MAPPING_GRID_TILES_H_

#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"
#include "shared/core/occupancy_grid.h"

namespace cartomatic::mapping {

// The level rule on a whole encoded grid: each coarse cell covers factor x
// factor fine cells. Odd sizes round up. REQUIRES: factor >= 1.
Grid2D<uint8_t> SubSample(const Grid2D<uint8_t>& encoded, int factor);

// Tile `key` of the level-`level` tiling of a log-odds grid, in the wire
// encoding (cells outside the grid unknown), with version 0.
// REQUIRES: 0 <= level <= 6 and the grid's origin a multiple of resolution *
// 2^level (grids grow in whole tiles of 64 cells, so this holds up to level 6).
MapTile ExtractTileAtLevel(const OccupancyGrid& grid, const TileKey& key, int level);

// The level-`level` tiles that contain any of the level-0 tiles `changed`
// (keys from the grid's TileTracker), each once, ordered by (tx, ty), each with
// version = the sum of the versions of the level-0 tiles it covers (so it
// grows whenever any of them changes). REQUIRES: as ExtractTileAtLevel.
std::vector<MapTile> ExtractChangedTilesAtLevel(const OccupancyGrid& grid,
                                                std::span<const TileKey> changed, int level);

// How a tile's known cells combine with what a mosaic holds (a tile's unknown
// cells never change it).
enum class TileMerge : uint8_t {
  kReplace,       // The tile's known cells replace the mosaic's.
  kMaxOccupancy,  // The highest occupancy of the known ones (SubSample's rule).
};

// The smallest grid of `resolution` that holds the tiles `keys` (tile frame
// aligned, so its origin is a tile index times resolution * kTileSize, as an
// OccupancyGrid's); 0 x 0 at the mission origin when there are none.
MapLimits MosaicLimits(std::span<const TileKey> keys, double resolution);

// Writes the tile's known cells into `mosaic` (cells outside it are ignored).
// REQUIRES: the tile's resolution is the mosaic's, and the mosaic's origin a
// whole number of cells from the mission origin.
void MergeTile(const MapTile& tile, TileMerge merge, Grid2D<uint8_t>* mosaic);

// Tiles -> one grid: MosaicLimits of their keys, unknown where no tile knows a
// cell, the tiles merged in order. REQUIRES: every tile has `resolution`.
Grid2D<uint8_t> MosaicTiles(std::span<const MapTile> tiles, double resolution,
                            TileMerge merge = TileMerge::kReplace);

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_GRID_TILES_H_
