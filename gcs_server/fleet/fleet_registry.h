// The ground station's view of the fleet: each robot's latest state, whether
// it is alive (DDS liveliness of its writer, and how long it has been silent),
// and the alerts an operator must see — robot lost, silent, stuck or failed,
// battery low, robot does not know where it is (RobotStatus.localisation
// lost: one "error" alert per loss, and an "info" event when it relocalises).
// Alerts are raised once when the condition starts and cleared when it ends,
// so a stuck robot is one alert, not one per sample.
//
// Fed with plain values (the app converts DDS samples); decisions are taken on
// the `wall` times it is given, so tests drive it with a fake clock.
#ifndef CARTOMATIC_GCS_SERVER_FLEET_FLEET_REGISTRY_H_
#define CARTOMATIC_GCS_SERVER_FLEET_FLEET_REGISTRY_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

// FleetEvent::robot of an event about the whole fleet.
inline constexpr int kWholeFleet = -1;

struct FleetEvent {
  std::string kind;      // "robot" (mode change, joined) or "alert".
  std::string severity;  // "info", "warning", "error".
  int robot = 0;         // Or kWholeFleet.
  std::string message;
};

struct FleetRegistryOptions {
  Duration silent_after = std::chrono::seconds(3);  // No sample for this long: alert (wall).
  double battery_low = 0.20;                        // Alert below this state of charge.
};

struct RobotEntry {
  RobotStatus last;  // The latest RobotState sample.
  Time last_seen{};  // Wall (the injected clock).
  bool alive = true;
  std::string lost_reason;
  // Conditions currently raised (for raise-once/clear).
  bool silent = false;
  bool battery_alerted = false;
  bool localisation_alerted = false;  // A loss of localisation was raised.
  int localisation_losses = 0;        // Losses raised (one per loss).
};

// Not thread-safe: owned by the station's state lock.
class FleetRegistry {
 public:
  explicit FleetRegistry(const FleetRegistryOptions& options = {});

  // A RobotState sample arrived at wall time `wall`.
  std::vector<FleetEvent> OnState(const RobotStatus& state, Time wall);
  // Its writer lost liveliness (process gone, network cut).
  std::vector<FleetEvent> OnLost(int robot, const std::string& reason);
  // Periodic check for silent robots: a robot is silent when it has sent
  // nothing for silent_after while others kept reporting; when all are quiet,
  // one fleet-wide alert is raised instead.
  // Issue 18 §2 (alerts stay true): after a pause of the whole fleet or of the
  // station itself (two ticks silent_after apart: the station did not run,
  // so it heard nobody), the robots' samples come back one after the other;
  // each robot's silence is then counted from that moment, so the pause is
  // one event ("station did not hear the fleet for 3.1 s"), not a "silent"
  // and a "talking again" per robot.
  std::vector<FleetEvent> Tick(Time wall);
  // A robot of a resumed mission that never reported to this station: known
  // from now on as lost for `reason` (one alert). No-op for a known robot.
  std::vector<FleetEvent> MarkAbsent(int robot, const std::string& reason);

  const std::map<int, RobotEntry>& robots() const { return robots_; }
  std::vector<int> AliveRobots() const;
  bool Knows(int robot) const { return robots_.count(robot) != 0; }
  // Seconds since the robot's last sample at wall time `wall`.
  double SecondsSinceSeen(int robot, Time wall) const;

 private:
  FleetRegistryOptions options_;
  std::map<int, RobotEntry> robots_;
  bool fleet_silent_ = false;
  std::optional<Time> last_tick_;    // Wall of the previous Tick.
  std::optional<Time> heard_again_;  // The end of the last fleet-wide pause.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_FLEET_FLEET_REGISTRY_H_
