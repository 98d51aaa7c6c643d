#include "shared/core/occupancy_grid.h"

#include <algorithm>

namespace cartomatic {
namespace {

// Rounds a coordinate down / up to a whole tile of the mission frame.
double FloorToTile(double v, double tile_m) { return std::floor(v / tile_m) * tile_m; }
double CeilToTile(double v, double tile_m) { return std::ceil(v / tile_m) * tile_m; }

}  // namespace

OccupancyGrid::OccupancyGrid(const MapLimits& limits, const OccupancyGridOptions& options)
    : options_(options),
      hit_log_odds_(ProbabilityToLogOdds(options.hit_probability)),
      miss_log_odds_(ProbabilityToLogOdds(options.miss_probability)),
      obstacle_threshold_(0.5 * options.max_log_odds),
      min_log_odds_f_(static_cast<float>(options.min_log_odds)),
      max_log_odds_f_(static_cast<float>(options.max_log_odds)),
      log_odds_(limits, 0.0f),
      known_(limits, 0),
      global_offset_(GlobalCellOffset(limits)) {
  CARTO_CHECK(options.hit_probability > 0.5 && options.hit_probability < 1.0);
  CARTO_CHECK(options.miss_probability > 0.0 && options.miss_probability < 0.5);
  CARTO_CHECK(options.min_log_odds < 0.0 && options.max_log_odds > 0.0);
  CARTO_CHECK(global_offset_.x() % kTileSize == 0 && global_offset_.y() % kTileSize == 0);
}

OccupancyGrid OccupancyGrid::Covering(double resolution, const Eigen::Vector2d& min,
                                      const Eigen::Vector2d& max,
                                      const OccupancyGridOptions& options) {
  const double tile_m = resolution * kTileSize;
  const Eigen::Vector2d lo(FloorToTile(min.x(), tile_m), FloorToTile(min.y(), tile_m));
  const Eigen::Vector2d hi(CeilToTile(max.x(), tile_m), CeilToTile(max.y(), tile_m));
  const int tiles_x = std::max(1, static_cast<int>(std::lround((hi.x() - lo.x()) / tile_m)));
  const int tiles_y = std::max(1, static_cast<int>(std::lround((hi.y() - lo.y()) / tile_m)));
  return OccupancyGrid(MapLimits(resolution, lo, tiles_x * kTileSize, tiles_y * kTileSize),
                       options);
}

ObstacleFlip OccupancyGrid::Update(const CellIndex& c, double delta) {
  const int64_t idx = limits().Index(c);
  float& lo = log_odds_.data()[idx];
  // Fast path: most updates push a saturated cell against its clamp (free
  // space seen again and again) and change nothing.
  if (known_.data()[idx] &&
      ((delta < 0.0 && lo <= min_log_odds_f_) || (delta > 0.0 && lo >= max_log_odds_f_))) {
    return ObstacleFlip::kNone;
  }
  const bool was_obstacle = known_.data()[idx] && lo > obstacle_threshold_;
  const float updated = static_cast<float>(
      std::clamp(static_cast<double>(lo) + delta, options_.min_log_odds, options_.max_log_odds));
  const bool changed = updated != lo || !known_.data()[idx];
  lo = updated;
  known_.data()[idx] = 1;
  const bool is_obstacle = lo > obstacle_threshold_;
  if (changed) tiles_.MarkDirty(TileOfGlobalCell(c + global_offset_));
  if (is_obstacle == was_obstacle) return ObstacleFlip::kNone;
  return is_obstacle ? ObstacleFlip::kBecameObstacle : ObstacleFlip::kStoppedBeingObstacle;
}

bool OccupancyGrid::GrowToInclude(const Eigen::Vector2d& p, double margin) {
  const MapLimits& old = limits();
  const Eigen::Vector2d lo = p.array() - margin;
  const Eigen::Vector2d hi = p.array() + margin;
  if (lo.x() >= old.origin().x() && lo.y() >= old.origin().y() && hi.x() < old.max().x() &&
      hi.y() < old.max().y()) {
    return false;
  }
  OccupancyGrid grown =
      Covering(old.resolution(), old.origin().cwiseMin(lo), old.max().cwiseMax(hi), options_);
  const CellIndex shift = GlobalCellOffset(old) - grown.global_offset_;
  for (int j = 0; j < old.height(); ++j) {
    const int64_t src = int64_t{j} * old.width();
    const int64_t dst = grown.limits().Index(CellIndex(shift.x(), shift.y() + j));
    std::copy_n(log_odds_.data().begin() + src, old.width(), grown.log_odds_.data().begin() + dst);
    std::copy_n(known_.data().begin() + src, old.width(), grown.known_.data().begin() + dst);
  }
  log_odds_ = std::move(grown.log_odds_);
  known_ = std::move(grown.known_);
  global_offset_ = grown.global_offset_;
  return true;
}

Grid2D<uint8_t> OccupancyGrid::Encode() const {
  Grid2D<uint8_t> out(limits(), kUnknownCell);
  for (size_t k = 0; k < out.data().size(); ++k) {
    if (!known_.data()[k]) continue;
    out.data()[k] =
        static_cast<uint8_t>(std::lround(100.0 * LogOddsToProbability(log_odds_.data()[k])));
  }
  return out;
}

Grid2D<uint8_t> OccupancyGrid::ObstacleMask() const {
  Grid2D<uint8_t> out(limits(), 0);
  for (size_t k = 0; k < out.data().size(); ++k) {
    out.data()[k] = known_.data()[k] && log_odds_.data()[k] > obstacle_threshold_;
  }
  return out;
}

Grid2D<uint8_t> OccupancyGrid::FreeMask() const {
  Grid2D<uint8_t> out(limits(), 0);
  for (size_t k = 0; k < out.data().size(); ++k) {
    out.data()[k] = known_.data()[k] && log_odds_.data()[k] <= obstacle_threshold_;
  }
  return out;
}

}  // namespace cartomatic
