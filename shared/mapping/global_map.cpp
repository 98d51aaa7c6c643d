#include "shared/mapping/global_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "shared/mapping/grid_tiles.h"

namespace cartomatic::mapping {

GlobalMap::GlobalMap(const GlobalMapOptions& options) : options_(options) {}

Status ValidateKeyframe(const Keyframe& keyframe, const GlobalMapOptions& options) {
  const LaserScan& scan = keyframe.scan;
  const Pose2& pose = keyframe.pose;
  if (scan.ranges.empty()) return InvalidArgumentError("keyframe scan has no beams");
  if (scan.ranges.size() > options.max_beams) {
    return InvalidArgumentError("keyframe scan has " + std::to_string(scan.ranges.size()) +
                                " beams, more than " + std::to_string(options.max_beams));
  }
  if (!(std::abs(scan.angle_increment) > 0.0) || !std::isfinite(scan.angle_min)) {
    return InvalidArgumentError("keyframe scan has a zero or non-finite angle increment");
  }
  const Eigen::Vector2d p = pose.translation();
  if (!p.allFinite() || !std::isfinite(pose.theta()) ||
      p.cwiseAbs().maxCoeff() > options.max_coordinate) {
    return InvalidArgumentError("keyframe pose is not finite or beyond " +
                                std::to_string(options.max_coordinate) + " m");
  }
  const Pose2& mount = keyframe.sensor_in_robot;
  if (!mount.translation().allFinite() || !std::isfinite(mount.theta())) {
    return InvalidArgumentError("keyframe sensor mount is not finite");
  }
  return Status::Ok();
}

Status GlobalMap::Insert(const Keyframe& keyframe, double t) {
  CARTO_RETURN_IF_ERROR(ValidateKeyframe(keyframe, options_));
  const LaserScan& scan = keyframe.scan;
  const Pose2& pose = keyframe.pose;
  const Pose2 sensor = pose * keyframe.sensor_in_robot;
  if (options_.extent && !options_.extent->Contains(sensor.translation())) {
    const MapExtent& e = *options_.extent;
    char text[192];
    std::snprintf(text, sizeof text,
                  "keyframe LIDAR at (%.1f, %.1f) m is outside the mission's area "
                  "[%.1f, %.1f] x [%.1f, %.1f] m",
                  sensor.x(), sensor.y(), e.min.x(), e.max.x(), e.min.y(), e.max.y());
    return OutOfRangeError(text);
  }
  const ScanRays rays = ComputeScanRays(sensor, scan, options_.insertion);
  // The grid this scan would need (as OccupancyGrid grows: whole tiles).
  Eigen::Vector2d lo = rays.lo.array() - options_.insertion.grow_margin;
  Eigen::Vector2d hi = rays.hi.array() + options_.insertion.grow_margin;
  if (grid_) {
    lo = lo.cwiseMin(grid_->limits().origin());
    hi = hi.cwiseMax(grid_->limits().max());
  }
  const double tile_m = options_.resolution * kTileSize;
  const double width = std::ceil((hi.x() - lo.x()) / tile_m + 1) * kTileSize;
  const double height = std::ceil((hi.y() - lo.y()) / tile_m + 1) * kTileSize;
  const double cells = width * height;
  if (cells > static_cast<double>(options_.max_cells) ||
      std::max(width, height) > options_.max_side_cells) {
    char text[224];
    std::snprintf(text, sizeof text,
                  "keyframe at (%.1f, %.1f) m would grow the map to %.3g cells "
                  "(%.0f m x %.0f m), over the cap of %zu cells or %d per side",
                  pose.x(), pose.y(), cells, hi.x() - lo.x(), hi.y() - lo.y(), options_.max_cells,
                  options_.max_side_cells);
    return OutOfRangeError(text);
  }
  if (!grid_) {
    grid_ = OccupancyGrid::Covering(options_.resolution,
                                    rays.lo.array() - options_.insertion.grow_margin,
                                    rays.hi.array() + options_.insertion.grow_margin);
  }
  InsertScanRays(rays, options_.insertion, &*grid_);
  ++keyframes_;
  last_t_ = t;
  return Status::Ok();
}

void GlobalMap::Replace(GlobalMap&& rebuilt) {
  for (const auto& [key, versioned] : latest_) stale_.push_back(key);
  grid_ = std::move(rebuilt.grid_);
  rebuilt.grid_.reset();
  keyframes_ = rebuilt.keyframes_;
  last_t_ = std::max(last_t_, rebuilt.last_t_);
}

std::vector<VersionedTile> GlobalMap::TakeChanged() {
  std::vector<VersionedTile> out;
  std::vector<TileKey> dirty = std::move(stale_);
  stale_.clear();
  if (grid_) {
    const std::vector<TileKey> touched = grid_->tiles().TakeDirty();
    dirty.insert(dirty.end(), touched.begin(), touched.end());
  }
  if (dirty.empty()) return out;
  // Deterministic order (the tracker's is insertion order, which is too, but
  // sorting keeps versions independent of how cells were visited).
  std::sort(dirty.begin(), dirty.end(), [](const TileKey& a, const TileKey& b) {
    return a.ty != b.ty ? a.ty < b.ty : a.tx < b.tx;
  });
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  for (const TileKey& key : dirty) {
    MapTile tile;
    if (grid_) {
      tile = ExtractTileAtLevel(*grid_, key, 0);
    } else {  // Replaced by an empty map: every cell unknown.
      tile.key = key;
      tile.resolution = options_.resolution;
      tile.cells.fill(kUnknownCell);
    }
    auto it = latest_.find(key);
    // Log-odds moved but no cell's percent changed: nothing new to send.
    if (it != latest_.end() && it->second.tile.cells == tile.cells) continue;
    tile.version = ++sequence_;
    VersionedTile versioned{tile, last_t_};
    latest_[key] = versioned;
    out.push_back(std::move(versioned));
  }
  return out;
}

std::vector<VersionedTile> GlobalMap::TilesSince(uint64_t since) const {
  std::vector<VersionedTile> out;
  for (const auto& [key, versioned] : latest_) {
    if (versioned.tile.version > since) out.push_back(versioned);
  }
  std::sort(out.begin(), out.end(), [](const VersionedTile& a, const VersionedTile& b) {
    return a.tile.version < b.tile.version;
  });
  return out;
}

Grid2D<uint8_t> GlobalMap::Encoded() const {
  if (!grid_)
    return Grid2D<uint8_t>(MapLimits(options_.resolution, Eigen::Vector2d::Zero(), 0, 0),
                           kUnknownCell);
  return grid_->Encode();
}

namespace {

double KnownArea(const OccupancyGrid& grid) {
  const MapLimits& limits = grid.limits();
  int64_t known = 0;
  for (int j = 0; j < limits.height(); ++j) {
    for (int i = 0; i < limits.width(); ++i) known += grid.IsKnown(CellIndex(i, j)) ? 1 : 0;
  }
  return static_cast<double>(known) * limits.resolution() * limits.resolution();
}

double FreeCellArea(const OccupancyGrid& grid) {
  const MapLimits& limits = grid.limits();
  int64_t free = 0;
  for (int j = 0; j < limits.height(); ++j) {
    for (int i = 0; i < limits.width(); ++i) {
      const CellIndex c(i, j);
      free += grid.IsKnown(c) && grid.Probability(c) <= 0.25 ? 1 : 0;
    }
  }
  return static_cast<double>(free) * limits.resolution() * limits.resolution();
}

std::vector<Eigen::Vector2d> Frontiers(const OccupancyGrid& grid, const GlobalMapOptions& options) {
  std::vector<Eigen::Vector2d> out;
  const Grid2D<uint8_t> states = ClassifyCells(grid.Encode(), options.frontier_free_percent + 1);
  for (const FrontierCluster& f : DetectFrontierClusters(states, options.frontiers)) {
    out.push_back(f.centroid);
  }
  return out;
}

}  // namespace

double ExploredArea(const MapSnapshot& map) { return map.grid ? KnownArea(*map.grid) : 0.0; }

double FreeArea(const MapSnapshot& map) { return map.grid ? FreeCellArea(*map.grid) : 0.0; }

std::vector<Eigen::Vector2d> FrontierCentroids(const MapSnapshot& map) {
  if (!map.grid) return {};
  return Frontiers(*map.grid, map.options);
}

double GlobalMap::ExploredArea() const { return grid_ ? KnownArea(*grid_) : 0.0; }

double GlobalMap::FreeArea() const { return grid_ ? FreeCellArea(*grid_) : 0.0; }

std::vector<Eigen::Vector2d> GlobalMap::FrontierCentroids() const {
  if (!grid_) return {};
  return Frontiers(*grid_, options_);
}

}  // namespace cartomatic::mapping
