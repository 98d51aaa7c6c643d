// GroundStation: a station that starts after the mission began adopts it
// (issue 13 item 5: "a station that starts late ... still builds the complete
// final map"; docs/operations.md "A station that starts late"). The start
// comes from the fleet's durable MissionCommand history (mission_adoption.h);
// the robots' RobotState.keyframes_recorded says what they hold, and the
// ledger asks them for all of it (KeyframeRequest, docs/node.md "Keeping the
// keyframes"), so the final map is the one a station up from the start builds.
#include <algorithm>
#include <string>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/store_rows.h"

namespace cartomatic::gcs {
namespace {

std::string RobotList(const std::vector<int>& robots) {
  std::string list;
  for (int r : robots) list += (list.empty() ? "" : ", ") + std::to_string(r);
  return list;
}

EventRow MissionEvent(int64_t mission, std::string kind, std::string severity,
                      std::string message) {
  EventRow e;
  e.mission = mission;
  e.kind = std::move(kind);
  e.severity = std::move(severity);
  e.who = "system";
  e.message = std::move(message);
  return e;
}

}  // namespace

bool GroundStation::KnowsMission(int64_t id) const {
  return (live_mission_ && live_mission_->info.id == id) ||
         (finishing_ && finishing_->info.id == id) || (last_ended_ && last_ended_->id == id);
}

void GroundStation::OnMissionCommand(const MissionCommand& command) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const int64_t id = command.mission_id;
    const bool known = KnowsMission(id);
    adoption_.OnCommand(command, known, clock_->Now());
    // This station's own abort ended the mission before it was published; an
    // abort of the live mission from elsewhere (the runner publishing it
    // itself, another station) ends it here too, as the robots see it.
    if (command.kind == MissionCommandKind::kAbort && live_mission_ &&
        live_mission_->info.id == id && command.robot == kAllRobots) {
      RecordEvent(MissionEvent(id, "command", "info",
                               "abort of mission " + std::to_string(id) +
                                   " seen on the bus (not sent by this station)"),
                  &out);
      EndMission(MissionEnd::kAborted, &out);
    }
    Post(&out);
  }
  Deliver();
}

void GroundStation::AdoptDue() {
  MissionInfo mission;
  bool aborted = false;
  {
    Outbox refused;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (live_mission_ || starting_ || !adoption_.pending()) return;
      const Time wall = clock_->Now();
      std::optional<AdoptableMission> due = adoption_.Due(wall);
      if (!due) return;
      // Every robot: those the fleet's durable states have shown alive.
      std::vector<int> robots = due->robots.empty() ? fleet_.AliveRobots() : due->robots;
      if (!robots.empty()) {
        mission.id = due->id;
        mission.state = MissionState::kRunning;
        mission.robots = std::move(robots);
        mission.time_limit = due->time_limit && *due->time_limit > Duration::zero()
                                 ? *due->time_limit
                                 : options_.default_time_limit;
        mission.strategy = due->strategy;
        mission.created = wall;
        mission.started = due->started.value_or(mission_now_);
        mission.adopted = mission_now_;
        aborted = due->aborted;
        starting_ = true;  // Until the row exists: a start from the dashboard waits for it.
      } else {
        RecordEvent(MissionEvent(due->id, "alert", "warning",
                                 "mission " + std::to_string(due->id) +
                                     " was started before this station ran, but none of its "
                                     "robots is alive here: not adopted"),
                    &refused);
      }
      Post(&refused);
    }
    if (mission.id == 0) {
      Deliver();
      return;
    }
  }
  Result<int64_t> id = store_->CreateMission(RowOfMission(mission));
  std::unique_ptr<Live> ended;  // Destroyed (its graph's worker joined) after the lock.
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    starting_ = false;
    if (!id.ok()) {
      RecordEvent(MissionEvent(mission.id, "alert", "error",
                               "cannot adopt mission " + std::to_string(mission.id) +
                                   ", started before this station ran: " + id.status().ToString()),
                  &out);
    } else {
      ended = OpenLive(mission, &out);
      Live& live = *live_mission_;
      // What each robot has recorded so far: the ledger asks for all of it.
      uint32_t recorded = 0;
      for (int r : mission.robots) {
        if (auto it = fleet_.robots().find(r); it != fleet_.robots().end()) {
          live.ledger.OnRecorded(r, it->second.last.keyframes_recorded);
          recorded += it->second.last.keyframes_recorded;
        }
      }
      RecordEvent(
          MissionEvent(mission.id, "mission", "info",
                       "mission " + std::to_string(mission.id) + " adopted: started at t = " +
                           std::to_string(static_cast<int>(ToSeconds(*mission.started))) +
                           " s before this station ran, robots " + RobotList(mission.robots) +
                           "; asking them for their " + std::to_string(recorded) +
                           " recorded keyframes"),
          &out);
      out.messages.emplace_back(WithElapsed(live.info));
      if (aborted) {
        RecordEvent(MissionEvent(mission.id, "mission", "info",
                                 "its abort is in the fleet's command history: ended, still "
                                 "collecting its keyframes"),
                    &out);
        EndMission(MissionEnd::kAborted, &out);
      }
    }
    Post(&out);
  }
  Deliver();
}

}  // namespace cartomatic::gcs
