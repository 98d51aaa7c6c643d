#include "gcs_server/fleet/fleet_registry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cartomatic::gcs {
namespace {

std::string Percent(double fraction) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%.0f %%", 100.0 * fraction);
  return buffer;
}

std::string RobotName(int robot) { return "robot " + std::to_string(robot); }

std::string ModeName(RobotMode mode) { return std::string(RobotModeName(mode)); }

// Modes the operator must see as a fault.
bool IsFault(RobotMode mode) { return mode == RobotMode::kStuck || mode == RobotMode::kFailed; }

}  // namespace

FleetRegistry::FleetRegistry(const FleetRegistryOptions& options) : options_(options) {}

std::vector<FleetEvent> FleetRegistry::OnState(const RobotStatus& state, Time wall) {
  std::vector<FleetEvent> events;
  auto [it, joined] = robots_.try_emplace(state.robot);
  RobotEntry& entry = it->second;
  const std::string name = RobotName(state.robot);
  if (joined) {
    events.push_back(
        {"robot", "info", state.robot, name + " joined (" + ModeName(state.mode) + ")"});
  } else if (!entry.alive) {
    events.push_back({"robot", "info", state.robot, name + " is back"});
  } else if (entry.silent) {
    events.push_back({"robot", "info", state.robot, name + " is talking again"});
  }
  if (!joined && entry.last.mode != state.mode) {
    const bool bad = IsFault(state.mode);
    std::string message = name + " " + ModeName(entry.last.mode) + " -> " + ModeName(state.mode);
    if (!state.detail.empty()) message += ": " + state.detail;
    events.push_back({bad ? "alert" : "robot", bad ? "error" : "info", state.robot, message});
  } else if (joined && IsFault(state.mode)) {
    events.push_back(
        {"alert", "error", state.robot,
         name + " is " + ModeName(state.mode) + (state.detail.empty() ? "" : ": " + state.detail)});
  }
  // Localisation: one alert per loss, an event when it is found again.
  if (state.localisation == LocalisationState::kLost && !entry.localisation_alerted) {
    entry.localisation_alerted = true;
    ++entry.localisation_losses;
    std::string message = name + " does not know where it is (localisation lost, quality " +
                          Percent(state.localisation_quality) + ")";
    if (!state.detail.empty()) message += ": " + state.detail;
    events.push_back({"alert", "error", state.robot, message});
  } else if (state.localisation != LocalisationState::kLost && entry.localisation_alerted) {
    entry.localisation_alerted = false;
    events.push_back({"robot", "info", state.robot,
                      name + " relocalised (" +
                          std::string(LocalisationStateName(state.localisation)) + ", quality " +
                          Percent(state.localisation_quality) + ")"});
  }
  if (state.state_of_charge < options_.battery_low && !entry.battery_alerted) {
    events.push_back({"alert", "warning", state.robot,
                      name + " battery low (" + Percent(state.state_of_charge) + ")"});
    entry.battery_alerted = true;
  } else if (state.state_of_charge >= options_.battery_low + 0.05) {
    entry.battery_alerted = false;  // Hysteresis: a noisy reading does not re-raise.
  }
  entry.last = state;
  entry.last_seen = wall;
  entry.alive = true;
  entry.lost_reason.clear();
  entry.silent = false;
  return events;
}

std::vector<FleetEvent> FleetRegistry::OnLost(int robot, const std::string& reason) {
  auto it = robots_.find(robot);
  if (it == robots_.end() || !it->second.alive) return {};
  it->second.alive = false;
  it->second.lost_reason = reason;
  return {{"alert", "error", robot, RobotName(robot) + " lost: " + reason}};
}

std::vector<FleetEvent> FleetRegistry::MarkAbsent(int robot, const std::string& reason) {
  auto [it, added] = robots_.try_emplace(robot);
  if (!added) return {};
  it->second.last.robot = robot;
  it->second.alive = false;
  it->second.lost_reason = reason;
  return {{"alert", "error", robot, RobotName(robot) + " lost: " + reason}};
}

std::vector<FleetEvent> FleetRegistry::Tick(Time wall) {
  std::vector<FleetEvent> events;
  // The station itself did not run (paused, stalled): it heard nobody for
  // that long, whatever the robots did. One event; their silence restarts.
  const bool station_stalled = last_tick_ && wall - *last_tick_ >= options_.silent_after;
  const std::optional<Time> previous_tick = last_tick_;
  last_tick_ = wall;
  // When nobody talks, it is the clock (a paused or stalled simulator) or the
  // network, not each robot: one fleet alert instead of one per robot.
  std::optional<Time> newest;
  for (const auto& [id, entry] : robots_) {
    if (entry.alive && (!newest || entry.last_seen > *newest)) newest = entry.last_seen;
  }
  if (!newest) return events;
  const bool fleet_silent = wall - *newest >= options_.silent_after;
  if (!fleet_silent_ && (fleet_silent || station_stalled)) {
    char buffer[128];
    std::snprintf(
        buffer, sizeof buffer, "station did not hear the fleet for %.1f s (%s)",
        ToSeconds(wall - (station_stalled ? *previous_tick : *newest)),
        station_stalled ? "the station was not running" : "simulator paused or network down?");
    events.push_back({"alert", "warning", kWholeFleet, buffer});
    // Samples that arrived before this tick ended the pause already.
    if (!fleet_silent) heard_again_ = wall;
  } else if (!fleet_silent && fleet_silent_) {
    events.push_back({"robot", "info", kWholeFleet, "the station hears the fleet again"});
    heard_again_ = wall;
  }
  fleet_silent_ = fleet_silent;
  if (fleet_silent) return events;
  for (auto& [id, entry] : robots_) {
    if (!entry.alive || entry.silent) continue;
    // Silent: nothing for silent_after while the others kept reporting, and
    // since the last fleet-wide pause ended.
    const Time since = heard_again_ ? std::max(entry.last_seen, *heard_again_) : entry.last_seen;
    if (wall - since >= options_.silent_after &&
        *newest - entry.last_seen >= options_.silent_after) {
      entry.silent = true;
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, " silent for %.1f s", ToSeconds(wall - entry.last_seen));
      events.push_back({"alert", "warning", id, RobotName(id) + buffer});
    }
  }
  return events;
}

std::vector<int> FleetRegistry::AliveRobots() const {
  std::vector<int> out;
  for (const auto& [id, entry] : robots_) {
    if (entry.alive && !entry.silent) out.push_back(id);
  }
  return out;
}

double FleetRegistry::SecondsSinceSeen(int robot, Time wall) const {
  auto it = robots_.find(robot);
  return it == robots_.end() ? std::nan("") : ToSeconds(wall - it->second.last_seen);
}

}  // namespace cartomatic::gcs
