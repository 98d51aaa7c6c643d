#include "gcs_server/app/mission_mcap.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "gcs_server/http/foxglove_protocol.h"
#include "gcs_server/http/json_views.h"
#include "shared/io/mcap_writer.h"

namespace cartomatic::gcs {
namespace {

uint64_t Ns(double seconds) {
  return seconds <= 0 ? 0 : static_cast<uint64_t>(std::llround(seconds * 1e9));
}

struct Pending {
  uint64_t time = 0;
  std::string topic;
  std::string payload;
};

Keyframe KeyframeOf(const KeyframeRow& row) {
  Keyframe k;
  k.seq = row.seq;
  k.stamp = TimeFromSeconds(row.t);
  k.pose = row.pose;  // The stored pose is the one the map inserted the scan at.
  k.scan.stamp = k.stamp;
  k.scan.angle_min = row.angle_min;
  k.scan.angle_increment = row.angle_increment;
  k.scan.range_min = row.range_min;
  k.scan.range_max = row.range_max;
  k.scan.ranges.reserve(row.ranges_mm.size());
  for (uint16_t mm : row.ranges_mm) {
    k.scan.ranges.push_back(mm == 0 ? row.range_max : static_cast<float>(mm) * 1e-3f);
  }
  return k;
}

std::string StateJson(const PoseRow& p) {
  return nlohmann::json{{"id", p.robot},
                        {"t", p.t},
                        {"x", RoundTo(p.pose.x(), 0.001)},
                        {"y", RoundTo(p.pose.y(), 0.001)},
                        {"theta", RoundTo(p.pose.theta(), 0.001)},
                        {"mode", RobotModeName(p.mode)}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

Result<std::string> ExportMissionMcap(MissionSource& source) {
  return ExportMissionMcap(source, MissionMcapOptions{});
}

Result<std::string> ExportMissionMcap(MissionSource& source, const MissionMcapOptions& options) {
  const MissionInfo& mission = source.mission();
  const GroundStation& station = source.station();
  std::vector<Pending> pending;
  double last_t = mission.started ? ToSeconds(*mission.started) : 0.0;

  const Result<std::vector<PoseRow>>& poses = source.poses();
  if (!poses.ok()) return poses.status();
  for (const PoseRow& p : *poses) {
    RobotStatus status;
    status.robot = p.robot;
    status.stamp = TimeFromSeconds(p.t);
    status.pose = p.pose;
    pending.push_back({Ns(p.t), RobotTopic(p.robot, "pose"), PoseInFrameJson(status)});
    pending.push_back({Ns(p.t), RobotTopic(p.robot, "state"), StateJson(p)});
    last_t = std::max(last_t, p.t);
  }
  Result<std::vector<KeyframeRow>> keyframes = station.StoredKeyframes(mission.id);
  if (!keyframes.ok()) return keyframes.status();
  for (const KeyframeRow& row : *keyframes) {
    pending.push_back(
        {Ns(row.t), RobotTopic(row.robot, "scan"), LaserScanJson(row.robot, KeyframeOf(row))});
    last_t = std::max(last_t, row.t);
  }
  const Result<std::vector<EventRow>>& events = source.events();
  if (!events.ok()) return events.status();
  for (const EventRow& e : *events) {
    pending.push_back({Ns(e.t), e.kind == "command" ? "/commands" : "/events", EventLogJson(e)});
    last_t = std::max(last_t, e.t);
  }
  if (mission.ended) last_t = std::max(last_t, ToSeconds(*mission.ended));

  // The map: its state every map_period, each tile only when its version changed.
  const double first_t = mission.started ? ToSeconds(*mission.started) : 0.0;
  double period = std::max(1.0, ToSeconds(options.map_period));
  if ((last_t - first_t) / period > options.max_map_samples) {
    period = (last_t - first_t) / options.max_map_samples;
  }
  std::map<std::pair<int, int>, uint64_t> sent_version;
  auto add_tiles = [&](std::optional<Time> until) -> Status {
    Result<std::vector<mapping::VersionedTile>> tiles = station.Tiles(mission.id, until);
    if (!tiles.ok()) {
      // No map (yet): a recording without tiles.
      return tiles.status().code() == StatusCode::kNotFound ? Status::Ok() : tiles.status();
    }
    for (const mapping::VersionedTile& tile : *tiles) {
      uint64_t& version = sent_version[{tile.tile.key.tx, tile.tile.key.ty}];
      if (version != 0 && tile.tile.version <= version) continue;
      version = tile.tile.version;
      pending.push_back({Ns(tile.t), TileTopic(tile.tile.key), TileGridJson(tile)});
    }
    return Status::Ok();
  };
  for (double t = first_t + period; t < last_t; t += period) {
    CARTO_RETURN_IF_ERROR(add_tiles(TimeFromSeconds(t)));
  }
  CARTO_RETURN_IF_ERROR(add_tiles(std::nullopt));
  pending.push_back({Ns(last_t), "/mission", MissionJsonText(mission)});

  std::stable_sort(pending.begin(), pending.end(),
                   [](const Pending& a, const Pending& b) { return a.time < b.time; });
  io::McapWriterOptions writer_options;
  writer_options.compression =
      io::McapZstdAvailable() ? io::McapCompression::kZstd : io::McapCompression::kNone;
  // zstd level 1, not the writer's 3: the compression was 30 % of the export's
  // CPU (perf, hospital mission, issue 19 leftovers) for a file a few % smaller.
  writer_options.zstd_level = 1;
  io::McapWriter writer(writer_options);
  std::map<std::string, uint16_t, std::less<>> schemas;
  std::map<std::string, uint16_t, std::less<>> channels;
  auto schema_name_of = [](std::string_view topic) -> std::string_view {
    if (topic.rfind("/map/tile/", 0) == 0) return "foxglove.Grid";
    if (topic == "/events" || topic == "/commands") return "foxglove.Log";
    if (topic == "/mission") return "cartomatic.Mission";
    if (topic.ends_with("/pose")) return "foxglove.PoseInFrame";
    if (topic.ends_with("/scan")) return "foxglove.LaserScan";
    return "cartomatic.RobotState";
  };
  for (const Pending& p : pending) {
    auto channel = channels.find(p.topic);
    if (channel == channels.end()) {
      const std::string_view name = schema_name_of(p.topic);
      auto schema = schemas.find(name);
      if (schema == schemas.end()) {
        Result<uint16_t> id = writer.AddSchema(name, "jsonschema", FoxgloveSchema(name));
        if (!id.ok()) return id.status();
        schema = schemas.emplace(std::string(name), *id).first;
      }
      Result<uint16_t> id = writer.AddChannel(schema->second, p.topic, "json");
      if (!id.ok()) return id.status();
      channel = channels.emplace(p.topic, *id).first;
    }
    CARTO_RETURN_IF_ERROR(writer.AddMessage(channel->second, p.time, p.time, p.payload));
  }
  CARTO_RETURN_IF_ERROR(writer.Finish());
  return writer.TakeBytes();
}

}  // namespace cartomatic::gcs
