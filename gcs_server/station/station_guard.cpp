// The station protecting itself (issue 18 §2): security events of the HTTP
// layer as alerts, robots of a resumed mission that never come back, and the
// alerts of keyframes the map refused.
#include <algorithm>
#include <cstdio>

#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

void GroundStation::MarkAbsentRobots(Time wall, Outbox* out) {
  if (!resumed_at_) return;
  if (!live_mission_) {
    resumed_at_.reset();
    return;
  }
  const Duration waited = wall - *resumed_at_;
  if (waited < options_.resume_absent_after) return;
  resumed_at_.reset();
  char reason[96];
  std::snprintf(reason, sizeof reason, "not heard for %.0f s since the station restarted",
                ToSeconds(waited));
  for (int robot : live_mission_->plan.robots) {
    RecordFleetEvents(fleet_.MarkAbsent(robot, reason), out);
  }
}

void GroundStation::RecordRefusedKeyframe(Live* mission, int robot, const Keyframe& keyframe,
                                          const Status& why, Outbox* out) {
  // One bad robot can send thousands: the first few, then one per hundred.
  const int n = ++mission->refused_keyframes;
  if (n > 5 && n % 100 != 0) return;
  EventRow row;
  row.mission = mission->info.id;
  row.kind = "alert";
  row.severity = "warning";
  row.robot = robot;
  row.who = "system";
  row.t = ToSeconds(keyframe.stamp);
  row.message = "keyframe " + std::to_string(keyframe.seq) + " of robot " + std::to_string(robot) +
                " refused: " + why.message() + " (" + std::to_string(n) + " refused)";
  RecordEvent(std::move(row), out);
}

void GroundStation::RecordSecurityEvent(const std::string& message) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    EventRow row;
    row.mission = live_mission_ ? live_mission_->info.id : 0;
    row.kind = "alert";  // Shown with the fleet's alerts.
    row.message = "security: " + message;
    row.severity = "warning";
    row.who = "system";
    RecordEvent(std::move(row), &out);
  }
  Send(std::move(out));
}

}  // namespace cartomatic::gcs
