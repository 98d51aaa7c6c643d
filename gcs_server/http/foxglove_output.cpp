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

void FoxgloveOutput::PublishFleet(const FleetState& fleet) {
  const uint64_t now = NowNs();
  // The fleet state's own time (when the station built it), so that a
  // client's latency is "built -> received" from the 13-byte header.
  const int64_t wall_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(fleet.wall.time_since_epoch()).count();
  const uint64_t stamp = wall_ns > 0 ? static_cast<uint64_t>(wall_ns) : now;
  // /fleet first: the one message that holds everything.
  if (hub_.Due("/fleet", now, kIdleRefreshNs)) {
    hub_.Publish("/fleet", "cartomatic.FleetState", stamp, FleetStateJson(fleet));
  }
  for (const FleetRobot& robot : fleet.robots) {
    const int id = robot.status.robot;
    if (const std::string topic = RobotTopic(id, "pose"); hub_.Due(topic, now, kIdleRefreshNs)) {
      hub_.Publish(topic, "foxglove.PoseInFrame", stamp, PoseInFrameJson(robot.status));
    }
    if (const std::string topic = RobotTopic(id, "path"); hub_.Due(topic, now, kIdleRefreshNs)) {
      hub_.Publish(topic, "foxglove.PosesInFrame", stamp, PathJson(robot.status));
    }
    if (const std::string topic = RobotTopic(id, "state"); hub_.Due(topic, now, kIdleRefreshNs)) {
      hub_.Publish(topic, "cartomatic.RobotState", stamp, RobotStateJson(robot));
    }
  }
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

void FoxgloveOutput::PublishTiles(int64_t mission, const TileBatch& tiles) {
  const uint64_t now = NowNs();
  std::lock_guard<std::mutex> lock(tiles_mu_);
  for (const mapping::VersionedTile& tile : tiles) {
    const auto [it, first] = tile_versions_.try_emplace(
        {mission, tile.tile.key.tx, tile.tile.key.ty}, tile.tile.version);
    if (!first && tile.tile.version <= it->second) continue;  // An older batch, overtaken.
    it->second = tile.tile.version;
    hub_.Publish(TileTopic(tile.tile.key), "foxglove.Grid", now, TileGridJson(tile));
  }
  // Only the newest missions' versions are kept (a mission's tiles come from
  // its own map; older missions publish no more).
  while (!tile_versions_.empty() &&
         std::get<0>(tile_versions_.rbegin()->first) - std::get<0>(tile_versions_.begin()->first) >=
             static_cast<int64_t>(kMissionsKept)) {
    tile_versions_.erase(tile_versions_.begin());
  }
}

void FoxgloveOutput::PublishKeyframe(int robot, const Keyframe& keyframe) {
  const uint64_t now = NowNs();
  const std::string topic = RobotTopic(robot, "scan");
  if (!hub_.Due(topic, now, kIdleRefreshNs)) return;
  hub_.Publish(topic, "foxglove.LaserScan", now, LaserScanJson(robot, keyframe));
}

}  // namespace cartomatic::gcs
