// Geometry of a regular 2D grid (after Cartographer's mapping/2d/map_limits.h,
// but with the origin at the lower-left corner like ROS map_server).
//
// Cell (i, j): i counts along +x, j along +y. Cell (0, 0) covers
// [origin.x, origin.x + resolution) x [origin.y, origin.y + resolution).
// Linear index = j * width + i (row-major with rows of constant y).
#ifndef CARTOMATIC_SHARED_CORE_MAP_LIMITS_H_
#define CARTOMATIC_SHARED_CORE_MAP_LIMITS_H_

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "shared/core/status.h"

namespace cartomatic {

using CellIndex = Eigen::Array2i;

class MapLimits {
 public:
  MapLimits() = default;
  // REQUIRES: resolution > 0, width >= 0, height >= 0 (use Create for untrusted input).
  MapLimits(double resolution, const Eigen::Vector2d& origin, int width, int height)
      : resolution_(resolution), origin_(origin), width_(width), height_(height) {
    CARTO_CHECK(resolution > 0.0 && width >= 0 && height >= 0);
  }

  // Validating constructor for sizes read from files or the network.
  static Result<MapLimits> Create(double resolution, const Eigen::Vector2d& origin, int64_t width,
                                  int64_t height, int64_t max_cells);

  double resolution() const { return resolution_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int64_t num_cells() const { return int64_t{width_} * height_; }
  // World coordinates of the upper-right corner.
  Eigen::Vector2d max() const {
    return origin_ + Eigen::Vector2d(width_ * resolution_, height_ * resolution_);
  }

  // The cell containing a world point (may be outside the grid).
  CellIndex WorldToCell(const Eigen::Vector2d& p) const {
    return CellIndex(static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
                     static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_)));
  }
  // Continuous cell coordinates: cell (i, j) spans [i, i+1) x [j, j+1).
  Eigen::Vector2d WorldToGrid(const Eigen::Vector2d& p) const {
    return (p - origin_) / resolution_;
  }
  Eigen::Vector2d CellCenter(const CellIndex& c) const {
    return origin_ + Eigen::Vector2d((c.x() + 0.5) * resolution_, (c.y() + 0.5) * resolution_);
  }

  bool Contains(const CellIndex& c) const {
    return c.x() >= 0 && c.y() >= 0 && c.x() < width_ && c.y() < height_;
  }
  bool Contains(const Eigen::Vector2d& p) const { return Contains(WorldToCell(p)); }

  // REQUIRES: Contains(c).
  int64_t Index(const CellIndex& c) const { return int64_t{c.y()} * width_ + c.x(); }
  CellIndex IndexToCell(int64_t index) const {
    return CellIndex(static_cast<int>(index % width_), static_cast<int>(index / width_));
  }

  bool operator==(const MapLimits& o) const {
    return resolution_ == o.resolution_ && origin_ == o.origin_ && width_ == o.width_ &&
           height_ == o.height_;
  }

 private:
  double resolution_ = 0.05;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int width_ = 0;
  int height_ = 0;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_MAP_LIMITS_H_
