// A picture of a simulated run: the floor plan, each robot's path in its own
// colour and its final pose as a square with a heading tick. In memory only;
// the caller encodes and writes the image.
#ifndef CARTOMATIC_ROBOT_SIM_RENDER_H_
#define CARTOMATIC_ROBOT_SIM_RENDER_H_

#include <opencv2/core.hpp>
#include <vector>

#include "robot/sim/world.h"
#include "shared/core/pose2.h"

namespace cartomatic::sim {

struct RenderOptions {
  int pixels_per_cell = 1;  // Upscaling of the floor plan (1 = one pixel per cell).
  double body_side = 0.25;  // Drawn footprint side (m).
  int path_thickness = 1;   // Path line width (pixels).
};

// A distinct BGR colour for robot `index` (cycles after 10).
cv::Scalar RobotColour(int index);

// BGR image, row 0 at the top (largest y): walls black, free white, unknown grey.
// paths[k] and final_poses[k] belong to robot k; either list may be shorter.
cv::Mat RenderWorld(const World& world, const std::vector<std::vector<Pose2>>& paths,
                    const std::vector<Pose2>& final_poses, const RenderOptions& options = {});

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_RENDER_H_
