// Floor plans as images (in memory; reading and writing files is shared/io's
// job). ROS map_server semantics: image row 0 is the top of the map (largest
// y), dark is occupied.
#ifndef CARTOMATIC_ROBOT_SIM_FLOOR_PLAN_IMAGE_H_
#define CARTOMATIC_ROBOT_SIM_FLOOR_PLAN_IMAGE_H_

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>

#include "shared/core/grid2d.h"

namespace cartomatic::sim {

struct FloorPlanImageOptions {
  double occupied_threshold = 0.65;  // map_server occupied_thresh: darker is a wall (100).
  double free_threshold = 0.196;     // map_server free_thresh: lighter is free (0).
};

// A map_server image (8-bit grey, negate = 0) to a core occupancy grid:
// occupancy p = (255 - pixel) / 255; p > occupied_threshold -> 100,
// p < free_threshold -> 0, else unknown (255).
// REQUIRES: image is CV_8UC1 and not empty; resolution > 0.
Grid2D<uint8_t> OccupancyFromImage(const cv::Mat& image, double resolution,
                                   const Eigen::Vector2d& origin,
                                   const FloorPlanImageOptions& options = {});

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_FLOOR_PLAN_IMAGE_H_
