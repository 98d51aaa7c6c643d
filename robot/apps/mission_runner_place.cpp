// Issue 17 §6, the start area set from the dashboard's start dialog: the
// station publishes the operator's placement as a MissionCommand kPlace
// (docs/protocol.md), and this runner — which owns the scenario and the
// processes — puts the start area there (World::StartArea near the point),
// restarts the simulator and the nodes at the new starts and answers the
// station once every robot is idle again (docs/operations.md "Where the
// robots start").
#include <cmath>

#include "robot/apps/mission_runner_internal.h"
#include "robot/sim/scenario.h"
#include "robot/sim/world.h"
#include "shared/core/text_format.h"

namespace cartomatic::apps::mission_runner_internal {
namespace {

// Wall seconds the restarted nodes have to report idle before the placement
// counts as failed (the supervisor's own startup timeout ends the run later).
constexpr double kPlaceTimeoutS = 120.0;

}  // namespace

Result<std::vector<Pose2>> Mission::PlacedStarts(const StartPlacement& place) const {
  const MapLimits& limits = world_.occupancy.limits();
  if (!std::isfinite(place.point.x()) || !std::isfinite(place.point.y()) ||
      (place.heading && !std::isfinite(*place.heading))) {
    return InvalidArgumentError("the start " + FormatPoint2(place.point) + " is not finite");
  }
  if (!limits.Contains(limits.WorldToCell(place.point))) {
    return OutOfRangeError(
        "the start " + FormatPoint2(place.point) + " is outside the floor plan (" +
        FormatFixed2(limits.origin().x()) + ".." + FormatFixed2(limits.max().x()) + ", " +
        FormatFixed2(limits.origin().y()) + ".." + FormatFixed2(limits.max().y()) + ")");
  }
  const sim::World world(world_.occupancy);
  if (world.IsWall(place.point)) {
    return FailedPreconditionError("the start " + FormatPoint2(place.point) + " is in a wall");
  }
  sim::Scenario scenario = world_.scenario;
  scenario.starts.clear();
  scenario.start_near = place.point;
  scenario.start_heading = place.heading;
  return sim::ResolveStarts(world, scenario);
}

void Mission::ReportPlacement(uint32_t id, bool placed, const std::string& message) {
  Note(std::string(placed ? "placed" : "not placed") + " (placement " + std::to_string(id) +
       "): " + message);
  if (!station_) return;
  const std::vector<Pose2> none;
  if (Status s = station_->ReportPlacement(id, placed, message, placed ? starts_ : none); !s.ok()) {
    Note("could not tell the ground station: " + s.ToString());
  }
}

void Mission::Place(const StartPlacement& place) {
  Note("placement " + std::to_string(place.id) + ": the start area near " +
       FormatPoint2(place.point) +
       (place.heading ? ", heading " + FormatFixed2(*place.heading) + " rad" : std::string()));
  Result<std::vector<Pose2>> starts = PlacedStarts(place);
  if (!starts.ok()) {
    ReportPlacement(place.id, false, starts.status().message());
    return;
  }
  const std::vector<Pose2> before = starts_;
  starts_ = std::move(starts).value();
  if (Status s = WriteResolvedScenario(); !s.ok()) {
    starts_ = before;
    ReportPlacement(place.id, false, "cannot write the scenario: " + s.ToString());
    return;
  }
  Note("restarting the simulator and the robots at the new starts");
  // Between the old processes' end and the new ones' start: the old nodes'
  // last samples (their goodbyes) go to the old monitor, then a new one
  // waits for the new nodes, whose first idle state (their only one while
  // the simulator holds at t = 0) must reach it.
  auto forget_the_old_fleet = [this] {
    const auto drain_until = SteadyClock::now() + std::chrono::milliseconds(300);
    while (SteadyClock::now() < drain_until) (void)bus_->RunOnce(std::chrono::milliseconds(20));
    supervisor_->RestartStartup(ReachableFromStarts());
  };
  if (Status s = launcher_->RestartFleet(starts_, FromSeconds(options_.stop_grace_s),
                                         forget_the_old_fleet);
      !s.ok()) {
    // The fleet is gone: the supervisor's startup timeout ends the run.
    ReportPlacement(place.id, false, "restarting the fleet: " + s.ToString());
    return;
  }
  placing_ = place.id;
  placing_since_ = SteadyClock::now();
}

void Mission::FollowPlacements() {
  if (!options_.gcs || supervisor_->over()) return;
  if (auto refused = supervisor_->TakeRefusedPlacement()) {
    ReportPlacement(refused->first.id, false, refused->second);
  }
  if (std::optional<StartPlacement> place = supervisor_->TakePlacement()) {
    if (supervisor_->stage() != mission::MissionSupervisor::Stage::kStartup) {
      ReportPlacement(place->id, false, "a mission is running");
    } else {
      Place(*place);
    }
  }
  if (!placing_) return;
  if (supervisor_->ReadyToStart()) {
    std::string where;
    for (const Pose2& p : starts_) {
      where += (where.empty() ? "" : ", ") + FormatPoint2(p.translation());
    }
    ReportPlacement(*placing_, true, std::to_string(starts_.size()) + " robots ready at " + where);
    placing_.reset();
  } else if (std::chrono::duration<double>(SteadyClock::now() - placing_since_).count() >
             kPlaceTimeoutS) {
    ReportPlacement(*placing_, false,
                    "the robots did not come up at the new starts within " +
                        FormatFixed2(kPlaceTimeoutS) + " s; see " + options_.out_dir + "/logs");
    placing_.reset();
  }
}

}  // namespace cartomatic::apps::mission_runner_internal
