// Issue 17 §6: the GroundStation's side of the start dialog
// (station_placement.h). A placement is checked against the floor plan,
// published as a MissionCommand kPlace (mission id 0: before any mission)
// and answered by the launcher that runs the fleet (cartomatic mission,
// robot/apps/mission_runner_place.cpp) through POST
// /api/v1/placement/{id}/outcome.

#include "gcs_server/station/ground_station.h"
#include "shared/core/text_format.h"

namespace cartomatic::gcs {
namespace {

// `kind`: "command" for the operator's request, "mission" for its outcome.
EventRow PlacementEvent(std::string kind, std::string message, std::string severity,
                        std::string who) {
  EventRow e;
  e.mission = 0;  // Before any mission.
  e.kind = std::move(kind);
  e.message = std::move(message);
  e.severity = std::move(severity);
  e.who = std::move(who);
  return e;
}

}  // namespace

Result<PlacementInfo> GroundStation::PlaceStart(const PlacementRequest& request,
                                                const std::string& who) {
  CARTO_RETURN_IF_ERROR(CheckPlacement(request, options_.floor_plan.get()));
  Outbox out;
  PlacementInfo placement;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_ || starting_) {
      return FailedPreconditionError(
          (live_mission_ ? "mission " + std::to_string(live_mission_->info.id) + " is running"
                         : std::string("a mission is starting")) +
          ": the start area can only be moved before a start");
    }
    Result<PlacementInfo> begun = placements_.Begin(request, clock_->Now());
    if (!begun.ok()) return begun.status();
    placement = *begun;
    MissionCommand c = MissionCommand::Of(MissionCommandKind::kPlace);
    c.mission_id = 0;
    c.stamp = mission_now_;
    c.place = StartPlacement{placement.id, request.point, request.heading};
    out.commands.push_back(c);
    RecordEvent(
        PlacementEvent("command",
                       "placement " + std::to_string(placement.id) + ": the start area near (" +
                           FormatFixed2(request.point.x()) + ", " +
                           FormatFixed2(request.point.y()) + ")" +
                           (request.heading ? ", heading " + FormatFixed2(*request.heading) + " rad"
                                            : std::string()),
                       "info", who),
        &out);
    fleet_changed_ = true;
    Post(&out);
  }
  Deliver();
  return placement;
}

Result<PlacementInfo> GroundStation::AnswerPlacement(uint32_t id, bool placed, std::string message,
                                                     std::vector<Pose2> starts,
                                                     const std::string& who) {
  Outbox out;
  PlacementInfo placement;
  {
    std::lock_guard<std::mutex> lock(mu_);
    Result<PlacementInfo> answered =
        placements_.Answer(id, placed, std::move(message), std::move(starts), clock_->Now());
    if (!answered.ok()) return answered.status();
    placement = *answered;
    if (placed && !live_mission_) {
      // The simulator started again at t = 0: the mission clock follows it
      // (it never runs backwards on its own, station_clock.h).
      mission_clock_ = MissionClock();
      mission_now_ = Time{};
      truth_.clear();           // The old simulator's poses; the new one publishes its own.
      idle_keyframes_.clear();  // Taken at the old starts.
    }
    RecordEvent(PlacementEvent("mission",
                               "placement " + std::to_string(id) +
                                   (placed ? " placed: " : " refused: ") + placement.message,
                               placed ? "info" : "warning", who),
                &out);
    fleet_changed_ = true;
    Post(&out);
  }
  Deliver();
  return placement;
}

std::optional<PlacementInfo> GroundStation::Placement() const {
  std::lock_guard<std::mutex> lock(mu_);
  return placements_.last();
}

void GroundStation::ExpirePlacementLocked(Outbox* out) {
  std::optional<PlacementInfo> expired = placements_.Expire(clock_->Now());
  if (!expired) return;
  RecordEvent(
      PlacementEvent("mission",
                     "placement " + std::to_string(expired->id) + " refused: " + expired->message,
                     "warning", "system"),
      out);
  fleet_changed_ = true;
}

}  // namespace cartomatic::gcs
