// The Foxglove WebSocket protocol, socket-free (docs/api.md "Foxglove
// WebSocket"): the server's JSON messages (serverInfo, advertise, status), the
// binary message-data frame, the client's subscribe/unsubscribe parsed into
// typed values, and the station's typed output encoded as Foxglove schemas in
// JSON (the encoding the Foxglove viewer reads without a schema compiler).
//
// Written from the published specification: foxglove/ws-protocol,
// docs/spec.md (subprotocol "foxglove.websocket.v1"), and the message
// definitions of foxglove/schemas (foxglove.PoseInFrame, foxglove.LaserScan,
// foxglove.PosesInFrame, foxglove.Grid, foxglove.Log). Binary frames are
// little-endian: opcode 0x01, u32 subscription id, u64 timestamp (ns), payload.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_PROTOCOL_H_
#define CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_PROTOCOL_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "gcs_server/station/station_types.h"
#include "shared/core/fleet.h"
#include "shared/core/map_tiles.h"
#include "shared/core/status.h"

namespace cartomatic::gcs {

inline constexpr std::string_view kFoxglovePath = "/foxglove";
inline constexpr std::string_view kFoxgloveSubprotocol = "foxglove.websocket.v1";
// Every entity is drawn in this frame (the mission frame; no transforms).
inline constexpr std::string_view kFoxgloveFrame = "map";

// One advertised channel (JSON encoding, JSON Schema of schema_name).
struct FoxgloveChannel {
  uint32_t id = 0;
  std::string topic;        // "/robot0/pose", "/map/tile/3_-2", ...
  std::string schema_name;  // "foxglove.PoseInFrame", "cartomatic.RobotState", ...
};

// The JSON Schema text advertised for `schema_name` (empty for unknown names).
std::string_view FoxgloveSchema(std::string_view schema_name);

// {"op":"serverInfo",...}: no client capabilities, JSON message encoding.
std::string ServerInfoJson(std::string_view name, std::string_view session_id);
// {"op":"advertise","channels":[...]} with each channel's schema.
std::string AdvertiseJson(const std::vector<FoxgloveChannel>& channels);
// {"op":"status","level":0|1|2,"message":...}: 0 info, 1 warning, 2 error.
std::string StatusJson(int level, std::string_view message);
// Opcode 0x01 + subscription id + timestamp + payload.
// The 13 bytes in front of a message's payload in its frame (opcode 0x01,
// subscription id, timestamp; little-endian): MessageDataFrame without the
// payload, for a payload buffer shared across subscribers.
std::string MessageDataHeader(uint32_t subscription, uint64_t timestamp_ns);
std::string MessageDataFrame(uint32_t subscription, uint64_t timestamp_ns,
                             std::string_view payload);

// What a client may send (the server advertises no client capabilities).
struct FoxgloveSubscribe {
  struct Entry {
    uint32_t subscription = 0;
    uint32_t channel = 0;
  };
  std::vector<Entry> subscriptions;
};
struct FoxgloveUnsubscribe {
  std::vector<uint32_t> subscriptions;
};
using FoxgloveClientMessage = std::variant<FoxgloveSubscribe, FoxgloveUnsubscribe>;
// INVALID_ARGUMENT naming what is wrong: malformed JSON, an unknown or
// unsupported "op", a missing field or one of the wrong type.
Result<FoxgloveClientMessage> ParseFoxgloveClientMessage(std::string_view text);

// Topics of a robot's channels.
std::string RobotTopic(int robot, std::string_view leaf);  // "/robot3/pose"
std::string TileTopic(const TileKey& key);                 // "/map/tile/3_-2"

// The station's typed values as Foxglove JSON messages. Times are the mission
// clock; every pose is in kFoxgloveFrame.
std::string PoseInFrameJson(const RobotStatus& status);          // foxglove.PoseInFrame
std::string PathJson(const RobotStatus& status);                 // foxglove.PosesInFrame
std::string RobotStateJson(const FleetRobot& robot);             // cartomatic.RobotState
std::string FleetStateJson(const FleetState& fleet);             // cartomatic.FleetState
std::string LaserScanJson(int robot, const Keyframe& keyframe);  // foxglove.LaserScan
// foxglove.Grid of one 64 x 64 tile: one uint8 "occupancy" field (0..100 %,
// 255 unknown), placed at the tile's lower-left corner; data in base64.
std::string TileGridJson(const mapping::VersionedTile& tile);
std::string EventLogJson(const EventRow& event);          // foxglove.Log
std::string MissionJsonText(const MissionInfo& mission);  // cartomatic.Mission

// RFC 4648 base64 with padding (JSON encodes Foxglove `bytes` fields so).
std::string Base64(std::string_view bytes);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_PROTOCOL_H_
