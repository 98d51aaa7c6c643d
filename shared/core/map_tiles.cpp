#include "shared/core/map_tiles.h"

#include <algorithm>
#include <cmath>

namespace cartomatic {

CellIndex GlobalCellOffset(const MapLimits& limits) {
  const Eigen::Vector2d g = limits.origin() / limits.resolution();
  const Eigen::Vector2d r = g.array().round();
  CARTO_CHECK((g - r).cwiseAbs().maxCoeff() < 1e-6);
  return CellIndex(static_cast<int>(r.x()), static_cast<int>(r.y()));
}

void TileTracker::MarkDirty(const TileKey& key) {
  if (key == last_key_) return;
  last_key_ = key;
  Entry& e = versions_[key];
  if (!e.dirty) {
    e.dirty = true;
    dirty_.push_back(key);
  }
}

std::vector<TileKey> TileTracker::TakeDirty() {
  std::vector<TileKey> out;
  out.swap(dirty_);
  for (const TileKey& k : out) {
    Entry& e = versions_[k];
    e.dirty = false;
    ++e.version;
  }
  last_key_ = TileKey{INT32_MIN, INT32_MIN};
  return out;
}

uint64_t TileTracker::version(const TileKey& key) const {
  auto it = versions_.find(key);
  return it == versions_.end() ? 0 : it->second.version;
}

MapTile ExtractTile(const Grid2D<uint8_t>& encoded, const TileKey& key, uint64_t version,
                    int level) {
  MapTile tile;
  tile.key = key;
  tile.version = version;
  tile.level = level;
  tile.resolution = encoded.limits().resolution();
  tile.cells.fill(kUnknownCell);
  const CellIndex offset = GlobalCellOffset(encoded.limits());
  const int i0 = key.tx * kTileSize - offset.x();
  const int j0 = key.ty * kTileSize - offset.y();
  for (int r = 0; r < kTileSize; ++r) {
    const int j = j0 + r;
    if (j < 0 || j >= encoded.height()) continue;
    for (int c = 0; c < kTileSize; ++c) {
      const int i = i0 + c;
      if (i < 0 || i >= encoded.width()) continue;
      tile.cells[r * kTileSize + c] = encoded.at(i, j);
    }
  }
  return tile;
}

void ApplyTile(const MapTile& tile, Grid2D<uint8_t>* encoded) {
  const CellIndex offset = GlobalCellOffset(encoded->limits());
  const int i0 = tile.key.tx * kTileSize - offset.x();
  const int j0 = tile.key.ty * kTileSize - offset.y();
  for (int r = 0; r < kTileSize; ++r) {
    const int j = j0 + r;
    if (j < 0 || j >= encoded->height()) continue;
    for (int c = 0; c < kTileSize; ++c) {
      const int i = i0 + c;
      if (i < 0 || i >= encoded->width()) continue;
      encoded->at(i, j) = tile.cells[r * kTileSize + c];
    }
  }
}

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

}  // namespace cartomatic
