#include "robot/planning/trajectory.h"

namespace cartomatic::planning {

double PathLength(const Trajectory& trajectory) {
  double length = 0.0;
  for (size_t i = 1; i < trajectory.size(); ++i) {
    length += (trajectory[i].pose.translation() - trajectory[i - 1].pose.translation()).norm();
  }
  return length;
}

double TrajectoryDuration(const Trajectory& trajectory) {
  return trajectory.empty() ? 0.0 : trajectory.back().t - trajectory.front().t;
}

}  // namespace cartomatic::planning
