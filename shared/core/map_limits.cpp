#include "shared/core/map_limits.h"

#include <string>

namespace cartomatic {

Result<MapLimits> MapLimits::Create(double resolution, const Eigen::Vector2d& origin, int64_t width,
                                    int64_t height, int64_t max_cells) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    return InvalidArgumentError("resolution must be a positive finite number, got " +
                                std::to_string(resolution));
  }
  if (!origin.allFinite()) return InvalidArgumentError("origin must be finite");
  if (width <= 0 || height <= 0) {
    return InvalidArgumentError("map size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  if (width > max_cells / height) {
    return OutOfRangeError("map of " + std::to_string(width) + "x" + std::to_string(height) +
                           " cells exceeds the limit of " + std::to_string(max_cells) + " cells");
  }
  return MapLimits(resolution, origin, static_cast<int>(width), static_cast<int>(height));
}

}  // namespace cartomatic
