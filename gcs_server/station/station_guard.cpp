// The station protecting itself (issue 18 §2, §7): security events of the
// HTTP layer as alerts, robots of a resumed mission that never come back, the
// alerts of keyframes the map refused, and a store that cannot write (a full
// disk under the data folder).
#include <algorithm>
#include <cstdio>

#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {
namespace {

EventRow MakeStoreEvent(int64_t mission, const char* severity, std::string message) {
  EventRow row;
  row.mission = mission;
  row.kind = "alert";  // Shown with the fleet's alerts.
  row.severity = severity;
  row.who = "system";
  row.message = std::move(message);
  return row;
}

}  // namespace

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

void GroundStation::ReportClockRefusals(Outbox* out) {
  for (const MissionClock::Refusal& r : mission_clock_.TakeNewRefusals()) {
    EventRow row;
    row.mission = live_mission_ ? live_mission_->info.id : 0;
    row.kind = "alert";
    row.severity = "warning";
    row.robot = r.robot;
    row.who = "system";
    char message[192];
    std::snprintf(message, sizeof message,
                  "robot %d's clock is %.0f s ahead of the fleet's: its stamps do not move the "
                  "mission clock (one alert per robot)",
                  r.robot, ToSeconds(r.ahead));
    row.message = message;
    RecordEvent(std::move(row), out);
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
    Post(&out);
  }
  Deliver();
}

// Issue 18 §7. The SQLite store keeps a batch it could not write (a full
// disk, an I/O error) in its queue and retries it (SqliteStoreOptions::
// retry_interval); here the station tells the operator, once per episode, and
// says when it writes again. The alert itself is queued like every row: it
// reaches the dashboard at once and the database when space returns.
void GroundStation::WatchStore(Time wall, Outbox* out) {
  const StoreStats stats = store_->stats();
  StoreHealth& h = store_health_;
  h.waiting = stats.waiting;
  h.failed = stats.failed;
  const int64_t mission = live_mission_ ? live_mission_->info.id : 0;
  if (stats.write_blocked && h.writable) {
    h.writable = false;
    h.reason = stats.write_blocked_reason;
    h.blocked_since = wall;
    RecordEvent(MakeStoreEvent(mission, "error",
                               "store: the mission database cannot be written (" + h.reason +
                                   "): " + std::to_string(h.waiting) +
                                   " row(s) kept in memory and retried; nothing committed is lost"),
                out);
  } else if (!stats.write_blocked && !h.writable) {
    char message[160];
    std::snprintf(message, sizeof message,
                  "store: the mission database is written again after %.1f s (%s)",
                  ToSeconds(wall - h.blocked_since.value_or(wall)), h.reason.c_str());
    h.writable = true;
    h.reason.clear();
    h.blocked_since.reset();
    RecordEvent(MakeStoreEvent(mission, "info", message), out);
  }
  if (h.writable && retry_update_ && !out->mission_update) {
    out->mission_update = std::move(retry_update_);
    retry_update_.reset();
  }
}

}  // namespace cartomatic::gcs
