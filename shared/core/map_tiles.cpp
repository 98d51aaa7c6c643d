#include "shared/core/map_tiles.h"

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

}  // namespace cartomatic
