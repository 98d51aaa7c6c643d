#include "robot/sim/floor_plan_image.h"

#include "shared/core/status.h"

namespace cartomatic::sim {

Grid2D<uint8_t> OccupancyFromImage(const cv::Mat& image, double resolution,
                                   const Eigen::Vector2d& origin,
                                   const FloorPlanImageOptions& options) {
  CARTO_CHECK(!image.empty() && image.type() == CV_8UC1 && resolution > 0.0);
  Grid2D<uint8_t> grid(MapLimits(resolution, origin, image.cols, image.rows), 255);
  for (int row = 0; row < image.rows; ++row) {
    const uint8_t* pixels = image.ptr<uint8_t>(row);
    const int j = image.rows - 1 - row;
    for (int i = 0; i < image.cols; ++i) {
      const double p = (255.0 - pixels[i]) / 255.0;
      if (p > options.occupied_threshold) {
        grid.at(i, j) = 100;
      } else if (p < options.free_threshold) {
        grid.at(i, j) = 0;
      }
    }
  }
  return grid;
}

}  // namespace cartomatic::sim
