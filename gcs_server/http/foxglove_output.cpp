#include "gcs_server/http/foxglove_output.h"

#include <chrono>
#include <type_traits>
#include <variant>

namespace cartomatic::gcs {
namespace {

uint64_t NowNs() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

}  // namespace

bool FoxgloveOutput::IdleDue(int key, uint64_t now) {
  if (hub_.session_count() > 0) return true;
  std::lock_guard<std::mutex> lock(idle_mu_);
  auto [it, added] = idle_last_ns_.emplace(key, now);
  if (added) return true;
  if (now - it->second < kIdleRefreshNs) return false;
  it->second = now;
  return true;
}

void FoxgloveOutput::PublishFleet(const FleetState& fleet) {
  const uint64_t now = NowNs();
  if (!IdleDue(-1, now)) return;
  for (const FleetRobot& robot : fleet.robots) {
    const int id = robot.status.robot;
    hub_.Publish(RobotTopic(id, "pose"), "foxglove.PoseInFrame", now,
                 PoseInFrameJson(robot.status));
    hub_.Publish(RobotTopic(id, "path"), "foxglove.PosesInFrame", now, PathJson(robot.status));
    hub_.Publish(RobotTopic(id, "state"), "cartomatic.RobotState", now, RobotStateJson(robot));
  }
  hub_.Publish("/fleet", "cartomatic.FleetState", now, FleetStateJson(fleet));
}

void FoxgloveOutput::Publish(const LiveMessage& message) {
  const uint64_t now = NowNs();
  if (const auto* mission = std::get_if<MissionInfo>(&message)) {
    hub_.Publish("/mission", "cartomatic.Mission", now, MissionJsonText(*mission),
                 /*latest_wins=*/false);
  } else if (const auto* event = std::get_if<EventRow>(&message)) {
    hub_.Publish("/events", "foxglove.Log", now, EventLogJson(*event), /*latest_wins=*/false);
  }
  // Coverage and frontiers are the dashboard's; the state channels carry the rest.
}

void FoxgloveOutput::PublishTiles(int64_t, const TileBatch& tiles) {
  const uint64_t now = NowNs();
  for (const mapping::VersionedTile& tile : tiles) {
    hub_.Publish(TileTopic(tile.tile.key), "foxglove.Grid", now, TileGridJson(tile));
  }
}

void FoxgloveOutput::PublishKeyframe(int robot, const Keyframe& keyframe) {
  const uint64_t now = NowNs();
  if (!IdleDue(robot, now)) return;
  hub_.Publish(RobotTopic(robot, "scan"), "foxglove.LaserScan", now,
               LaserScanJson(robot, keyframe));
}

}  // namespace cartomatic::gcs
