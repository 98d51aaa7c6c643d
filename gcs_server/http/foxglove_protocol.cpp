#include "gcs_server/http/foxglove_protocol.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "gcs_server/http/foxglove_scene.h"
#include "gcs_server/http/json_views.h"
#include "gcs_server/http/request_handler.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

json TimeJson(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) seconds = 0;
  const double whole = std::floor(seconds);
  int64_t nsec = std::llround((seconds - whole) * 1e9);
  int64_t sec = static_cast<int64_t>(whole);
  if (nsec >= 1000000000) {
    ++sec;
    nsec -= 1000000000;
  }
  return {{"sec", sec}, {"nsec", nsec}};
}

json PoseJson(double x, double y, double theta) {
  return {{"position", {{"x", x}, {"y", y}, {"z", 0.0}}},
          {"orientation",
           {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(theta / 2)}, {"w", std::cos(theta / 2)}}}};
}

// JSON Schemas of the message types (the fields this server fills).
constexpr std::string_view kTimeSchema =
    R"({"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}})";

std::string PoseSchema() {
  return R"({"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}})";
}

std::string ObjectSchema(std::string_view title, std::string_view properties) {
  return std::string(R"({"title":")") + std::string(title) + R"(","type":"object","properties":{)" +
         std::string(properties) + "}}";
}

struct Schemas {
  std::string pose_in_frame, poses_in_frame, laser_scan, grid, log, robot_state, fleet_state,
      mission;
  Schemas() {
    const std::string time = std::string(R"("timestamp":)") + std::string(kTimeSchema);
    const std::string frame = R"("frame_id":{"type":"string"})";
    const std::string pose = R"("pose":)" + PoseSchema();
    pose_in_frame = ObjectSchema("foxglove.PoseInFrame", time + "," + frame + "," + pose);
    poses_in_frame = ObjectSchema(
        "foxglove.PosesInFrame",
        time + "," + frame + R"(,"poses":{"type":"array","items":)" + PoseSchema() + "}");
    laser_scan = ObjectSchema(
        "foxglove.LaserScan",
        time + "," + frame + "," + pose +
            R"(,"start_angle":{"type":"number"},"end_angle":{"type":"number"},"ranges":{"type":"array","items":{"type":"number"}},"intensities":{"type":"array","items":{"type":"number"}})");
    grid = ObjectSchema(
        "foxglove.Grid",
        time + "," + frame + "," + pose +
            R"(,"column_count":{"type":"integer"},"cell_size":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"}}},"row_stride":{"type":"integer"},"cell_stride":{"type":"integer"},"fields":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"offset":{"type":"integer"},"type":{"type":"integer"}}}},"data":{"type":"string","contentEncoding":"base64"})");
    log = ObjectSchema(
        "foxglove.Log",
        time +
            R"(,"level":{"type":"integer"},"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer"})");
    robot_state = ObjectSchema(
        "cartomatic.RobotState",
        R"("id":{"type":"integer"},"x":{"type":"number"},"y":{"type":"number"},"theta":{"type":"number"},"v":{"type":"number"},"w":{"type":"number"},"battery":{"type":"number"},"mode":{"type":"string"},"alive":{"type":"boolean"},"localisation":{"type":"string"},"distance":{"type":"number"},"frontiers":{"type":"integer"})");
    fleet_state = ObjectSchema(
        "cartomatic.FleetState",
        R"("t":{"type":"number"},"wall_ms":{"type":"integer"},"wall_ns":{"type":"integer"},"mission":{"type":["object","null"]},"robots":{"type":"array"},"dropped_samples":{"type":"integer"})");
    mission = ObjectSchema(
        "cartomatic.Mission",
        R"("id":{"type":"integer"},"state":{"type":"string"},"robots":{"type":"array"})");
  }
};

const Schemas& AllSchemas() {
  static const Schemas* const schemas = new Schemas();
  return *schemas;
}

Status Invalid(std::string what) { return InvalidArgumentError(std::move(what)); }

Result<uint32_t> U32Field(const json& object, const char* field, std::string_view where) {
  const auto it = object.find(field);
  if (it == object.end()) {
    return Invalid(std::string(where) + ": missing field '" + field + "'");
  }
  if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<int64_t>() >= 0)) {
    return Invalid(std::string(where) + ": field '" + field + "' must be an integer >= 0");
  }
  const uint64_t value = it->get<uint64_t>();
  if (value > std::numeric_limits<uint32_t>::max()) {
    return Invalid(std::string(where) + ": field '" + field + "' must fit in 32 bits");
  }
  return static_cast<uint32_t>(value);
}

}  // namespace

std::string_view FoxgloveSchema(std::string_view schema_name) {
  const Schemas& s = AllSchemas();
  if (schema_name == "foxglove.PoseInFrame") return s.pose_in_frame;
  if (schema_name == "foxglove.PosesInFrame") return s.poses_in_frame;
  if (schema_name == "foxglove.LaserScan") return s.laser_scan;
  if (schema_name == "foxglove.Grid") return s.grid;
  if (schema_name == "foxglove.Log") return s.log;
  if (schema_name == "cartomatic.RobotState") return s.robot_state;
  if (schema_name == "cartomatic.FleetState") return s.fleet_state;
  if (schema_name == "cartomatic.Mission") return s.mission;
  return FoxgloveSceneSchema(schema_name);  // foxglove.SceneUpdate, foxglove.PointCloud.
}

std::string ServerInfoJson(std::string_view name, std::string_view session_id) {
  return DumpJson({{"op", "serverInfo"},
                   {"name", name},
                   {"capabilities", json::array()},
                   {"supportedEncodings", json::array({"json"})},
                   {"metadata", {{"frame", kFoxgloveFrame}}},
                   {"sessionId", session_id}});
}

std::string AdvertiseJson(const std::vector<FoxgloveChannel>& channels) {
  json list = json::array();
  for (const FoxgloveChannel& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", "json"},
                    {"schemaName", c.schema_name},
                    {"schema", FoxgloveSchema(c.schema_name)},
                    {"schemaEncoding", "jsonschema"}});
  }
  return DumpJson({{"op", "advertise"}, {"channels", std::move(list)}});
}

std::string StatusJson(int level, std::string_view message) {
  return DumpJson({{"op", "status"}, {"level", level}, {"message", message}});
}

std::string MessageDataHeader(uint32_t subscription, uint64_t timestamp_ns) {
  std::string header(13, '\0');
  header[0] = 0x01;
  for (int i = 0; i < 4; ++i) header[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) header[5 + i] = static_cast<char>((timestamp_ns >> (8 * i)) & 0xff);
  return header;
}

std::string MessageDataFrame(uint32_t subscription, uint64_t timestamp_ns,
                             std::string_view payload) {
  std::string frame = MessageDataHeader(subscription, timestamp_ns);
  frame.append(payload);
  return frame;
}

Result<FoxgloveClientMessage> ParseFoxgloveClientMessage(std::string_view text) {
  const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) return Invalid("malformed JSON");
  if (!message.is_object()) return Invalid("a message is a JSON object");
  const auto op = message.find("op");
  if (op == message.end() || !op->is_string()) {
    return Invalid("a message has a string field 'op'");
  }
  const std::string& name = op->get_ref<const std::string&>();
  if (name == "subscribe") {
    const auto list = message.find("subscriptions");
    if (list == message.end() || !list->is_array()) {
      return Invalid("subscribe: field 'subscriptions' must be an array");
    }
    FoxgloveSubscribe out;
    for (const json& entry : *list) {
      if (!entry.is_object()) return Invalid("subscribe: each subscription is an object");
      Result<uint32_t> id = U32Field(entry, "id", "subscribe");
      if (!id.ok()) return id.status();
      Result<uint32_t> channel = U32Field(entry, "channelId", "subscribe");
      if (!channel.ok()) return channel.status();
      out.subscriptions.push_back({*id, *channel});
    }
    return FoxgloveClientMessage(std::move(out));
  }
  if (name == "unsubscribe") {
    const auto list = message.find("subscriptionIds");
    if (list == message.end() || !list->is_array()) {
      return Invalid("unsubscribe: field 'subscriptionIds' must be an array");
    }
    FoxgloveUnsubscribe out;
    for (const json& id : *list) {
      if (!id.is_number_unsigned() || id.get<uint64_t>() > std::numeric_limits<uint32_t>::max()) {
        return Invalid("unsubscribe: 'subscriptionIds' must hold 32-bit integers >= 0");
      }
      out.subscriptions.push_back(id.get<uint32_t>());
    }
    return FoxgloveClientMessage(std::move(out));
  }
  return Invalid("op '" + name.substr(0, 64) +
                 "' is not supported (this server takes subscribe and unsubscribe)");
}

std::string RobotTopic(int robot, std::string_view leaf) {
  return "/robot" + std::to_string(robot) + "/" + std::string(leaf);
}

std::string TileTopic(const TileKey& key) {
  return "/map/tile/" + std::to_string(key.tx) + "_" + std::to_string(key.ty);
}

std::string PoseInFrameJson(const RobotStatus& status) {
  const Pose2& p = status.pose;
  return DumpJson({{"timestamp", TimeJson(ToSeconds(status.stamp))},
                   {"frame_id", kFoxgloveFrame},
                   {"pose", PoseJson(p.x(), p.y(), p.theta())}});
}

std::string PathJson(const RobotStatus& status) {
  json poses = json::array();
  for (size_t i = 0; i < status.path.size(); ++i) {
    const Eigen::Vector2d& a = status.path[i];
    const Eigen::Vector2d& b = i + 1 < status.path.size() ? status.path[i + 1] : a;
    const double heading = (b - a).norm() > 0 ? std::atan2(b.y() - a.y(), b.x() - a.x()) : 0.0;
    poses.push_back(PoseJson(a.x(), a.y(), heading));
  }
  return DumpJson({{"timestamp", TimeJson(ToSeconds(status.stamp))},
                   {"frame_id", kFoxgloveFrame},
                   {"poses", std::move(poses)}});
}

std::string RobotStateJson(const FleetRobot& robot) {
  FleetState one;
  one.robots.push_back(robot);
  json robots = FleetJson(one)["robots"];
  return DumpJson(robots.at(0));
}

std::string FleetStateJson(const FleetState& fleet) {
  json j = FleetJson(fleet);
  j["wall_ns"] =
      std::chrono::duration_cast<std::chrono::nanoseconds>(fleet.wall.time_since_epoch()).count();
  return DumpJson(j);
}

namespace {

// Appends a range in metres rounded to the millimetre ("1.234", "0.5", "3"),
// or null: the scan's hot loop, written without a JSON value per beam.
void AppendRange(float metres, std::string* out) {
  const long long mm = std::llround(static_cast<double>(metres) * 1000.0);
  char buffer[32];
  char* end = std::to_chars(buffer, buffer + sizeof buffer, mm / 1000).ptr;
  if (mm < 0 && mm > -1000) {  // -0.xyz: the integer part lost its sign.
    out->push_back('-');
  }
  out->append(buffer, end);
  int frac = static_cast<int>(std::llabs(mm % 1000));
  if (frac == 0) return;
  char digits[4] = {static_cast<char>('0' + frac / 100), static_cast<char>('0' + frac / 10 % 10),
                    static_cast<char>('0' + frac % 10), 0};
  int n = 3;
  while (digits[n - 1] == '0') --n;
  out->push_back('.');
  out->append(digits, static_cast<size_t>(n));
}

}  // namespace

std::string LaserScanJson(int robot, const Keyframe& keyframe) {
  (void)robot;
  const Pose2 sensor = keyframe.pose * keyframe.sensor_in_robot;
  const LaserScan& scan = keyframe.scan;
  const double end = scan.ranges.empty() ? scan.angle_min : scan.BeamAngle(scan.ranges.size() - 1);
  // Every field but the ranges through the JSON library; the ranges (1081
  // beams a scan, every keyframe of a recording) appended as text, one
  // serialisation with no JSON value per beam (issue 19 leftovers: the MCAP
  // export's cost was the scans).
  std::string out = DumpJson({{"timestamp", TimeJson(ToSeconds(keyframe.stamp))},
                              {"frame_id", kFoxgloveFrame},
                              {"pose", PoseJson(sensor.x(), sensor.y(), sensor.theta())},
                              {"start_angle", scan.angle_min},
                              {"end_angle", end},
                              {"intensities", json::array()}});
  out.pop_back();  // The closing brace.
  out.reserve(out.size() + 16 + 7 * scan.ranges.size());
  out += ",\"ranges\":[";
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    if (k > 0) out.push_back(',');
    // Foxglove draws every finite range: a no-return is +inf, which JSON lacks.
    if (scan.IsReturn(k)) {
      AppendRange(scan.ranges[k], &out);
    } else {
      out += "null";
    }
  }
  out += "]}";
  return out;
}

std::string TileGridJson(const mapping::VersionedTile& versioned) {
  const MapTile& tile = versioned.tile;
  const double edge = kTileSize * tile.resolution;
  const std::string_view cells(reinterpret_cast<const char*>(tile.cells.data()), tile.cells.size());
  return DumpJson({{"timestamp", TimeJson(versioned.t)},
                   {"frame_id", kFoxgloveFrame},
                   {"pose", PoseJson(tile.key.tx * edge, tile.key.ty * edge, 0.0)},
                   {"column_count", kTileSize},
                   {"cell_size", {{"x", tile.resolution}, {"y", tile.resolution}}},
                   {"row_stride", kTileSize},
                   {"cell_stride", 1},
                   // NumericType UINT8 = 1.
                   {"fields", json::array({{{"name", "occupancy"}, {"offset", 0}, {"type", 1}}})},
                   {"data", Base64(cells)}});
}

std::string EventLogJson(const EventRow& event) {
  // LogLevel: 2 INFO, 3 WARNING, 4 ERROR.
  const int level = event.severity == "error" ? 4 : event.severity == "warning" ? 3 : 2;
  std::string name = event.kind;
  if (event.robot) name += "/robot" + std::to_string(*event.robot);
  return DumpJson({{"timestamp", TimeJson(event.t)},
                   {"level", level},
                   {"message", event.message},
                   {"name", name},
                   {"file", event.who},
                   {"line", 0}});
}

std::string MissionJsonText(const MissionInfo& mission) { return DumpJson(MissionJson(mission)); }

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t v = (uint32_t{static_cast<uint8_t>(bytes[i])} << 16) |
                       (uint32_t{static_cast<uint8_t>(bytes[i + 1])} << 8) |
                       uint32_t{static_cast<uint8_t>(bytes[i + 2])};
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (const size_t rest = bytes.size() - i; rest > 0) {
    uint32_t v = uint32_t{static_cast<uint8_t>(bytes[i])} << 16;
    if (rest == 2) v |= uint32_t{static_cast<uint8_t>(bytes[i + 1])} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace cartomatic::gcs
