// Test fixture: a robot's state as the station receives it (RobotState over
// DDS), by mode name, at simulated time t, standing at (x, 1).
#ifndef CARTOMATIC_GCS_SERVER_STATION_TESTING_ROBOT_STATE_H_
#define CARTOMATIC_GCS_SERVER_STATION_TESTING_ROBOT_STATE_H_

#include <string>

#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/time.h"

namespace cartomatic::gcs::testing {

// REQUIRES: mode is a RobotMode name ("idle", "exploring", ...).
inline RobotStatus RobotState(int id, const std::string& mode, double t, double x = 1.0) {
  RobotStatus s;
  s.robot = id;
  s.mode = RobotModeFromName(mode).value();
  s.stamp = TimeFromSeconds(t);
  s.pose = Pose2(x, 1.0, 0.0);
  return s;
}

}  // namespace cartomatic::gcs::testing

#endif  // CARTOMATIC_GCS_SERVER_STATION_TESTING_ROBOT_STATE_H_
