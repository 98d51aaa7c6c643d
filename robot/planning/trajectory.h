// A time-stamped trajectory: what the 4D A* planner (paper §VI) produces and
// the trajectory follower (robot/control) consumes.
#ifndef CARTOMATIC_ROBOT_PLANNING_TRAJECTORY_H_
#define CARTOMATIC_ROBOT_PLANNING_TRAJECTORY_H_

#include <vector>

#include "shared/core/pose2.h"

namespace cartomatic::planning {

// One sample of the planned motion, in the map frame.
struct TrajectoryPoint {
  double t = 0.0;  // Seconds since the start of the trajectory.
  Pose2 pose;      // Body centre and heading.
  double v = 0.0;  // Forward speed (m/s), >= 0: the planner never reverses.
  double w = 0.0;  // Mean yaw rate since the previous sample (rad/s), counter-clockwise positive.
};

// Samples in increasing t; consecutive samples are at most the planner's
// sample spacing apart (footprint motion). Empty when planning failed.
using Trajectory = std::vector<TrajectoryPoint>;

// Length travelled by the body centre (m): sum of the sample-to-sample chords.
double PathLength(const Trajectory& trajectory);

// Duration (s) from the first to the last sample; 0 if empty.
double TrajectoryDuration(const Trajectory& trajectory);

}  // namespace cartomatic::planning

#endif  // CARTOMATIC_ROBOT_PLANNING_TRAJECTORY_H_
