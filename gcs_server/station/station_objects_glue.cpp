// The ground station's side of the objects (issue 16 §3-4): detections to the
// mission that takes the robot's keyframes. GroundStation members declared in
// ground_station.h; kept apart from ground_station.cpp.
#include <algorithm>

#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

void GroundStation::OnObjectDetection(int robot, const ObjectDetection& detection) {
  std::lock_guard<std::mutex> lock(mu_);
  mission_now_ = std::max(mission_now_, detection.stamp);
  ++objects_received_;
  if (KeyframeMission(robot) == nullptr) ++objects_outside_missions_;
}

}  // namespace cartomatic::gcs
