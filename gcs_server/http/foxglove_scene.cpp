#include "gcs_server/http/foxglove_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <utility>

#include "gcs_server/http/foxglove_protocol.h"
#include "gcs_server/http/request_handler.h"
#include "shared/core/objects.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

uint64_t NowNs() {  // The log time of a Foxglove message: the station's wall clock.
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

json TimeJson(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) seconds = 0;
  const double whole = std::floor(seconds);
  int64_t sec = static_cast<int64_t>(whole);
  int64_t nsec = std::llround((seconds - whole) * 1e9);
  if (nsec >= 1000000000) {
    ++sec;
    nsec -= 1000000000;
  }
  return {{"sec", sec}, {"nsec", nsec}};
}

json Vec3(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }

json PoseJson(double x, double y, double z, double yaw) {
  return {{"position", Vec3(x, y, z)},
          {"orientation",
           {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}}}};
}

json Rgba(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}

// An entity with every primitive list present (empty), as the schema has them.
json Entity(std::string id, double stamp_s) {
  json e = {{"timestamp", TimeJson(stamp_s)}, {"frame_id", kFoxgloveFrame}, {"id", std::move(id)},
            {"lifetime", TimeJson(0)},  // Zero: until replaced or deleted.
            {"frame_locked", false},          {"metadata", json::array()}};
  for (const char* list :
       {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}) {
    e[list] = json::array();
  }
  return e;
}

// Deletes every entity of the channel, then adds `entities`.
std::string SceneUpdate(json entities, double stamp_s) {
  json deletion = {{"timestamp", TimeJson(stamp_s)}, {"type", 1}, {"id", ""}};  // 1: ALL.
  return DumpJson({{"deletions", json::array({deletion})}, {"entities", std::move(entities)}});
}

json Text(double x, double y, double z, std::string text, json color) {
  return {{"pose", PoseJson(x, y, z, 0.0)}, {"billboard", true},         {"font_size", 14.0},
          {"scale_invariant", true},        {"color", std::move(color)}, {"text", std::move(text)}};
}

json WallColor(std::string_view type) {
  if (type == "plaster") return Rgba(0.85, 0.85, 0.80, 0.9);
  if (type == "brick") return Rgba(0.70, 0.30, 0.20, 0.9);
  if (type == "glass") return Rgba(0.40, 0.75, 0.95, 0.4);
  return Rgba(0.55, 0.55, 0.55, 0.7);  // unknown
}

// JSON Schemas (the fields this server fills).
constexpr std::string_view kTime =
    R"({"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}})";
constexpr std::string_view kVec3 =
    R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})";
constexpr std::string_view kColor =
    R"({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}})";

std::string PoseSchema() {
  return std::string(R"({"type":"object","properties":{"position":)") + std::string(kVec3) +
         R"(,"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}})";
}

std::string Array(std::string_view items) {
  return std::string(R"({"type":"array","items":)") + std::string(items) + "}";
}

std::string Object(std::string_view title, std::string_view properties) {
  std::string s = R"({"type":"object",)";
  if (!title.empty()) s += R"("title":")" + std::string(title) + R"(",)";
  return s + R"("properties":{)" + std::string(properties) + "}}";
}

struct SceneSchemas {
  std::string scene_update, point_cloud;
  SceneSchemas() {
    const std::string t(kTime), v(kVec3), c(kColor), pose = PoseSchema();
    const std::string cube =
        Object("", R"("pose":)" + pose + R"(,"size":)" + v + R"(,"color":)" + c);
    const std::string line = Object(
        "", R"("type":{"type":"integer"},"pose":)" + pose +
                R"(,"thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":)" +
                Array(v) + R"(,"color":)" + c + R"(,"colors":)" + Array(c) +
                R"(,"indices":{"type":"array","items":{"type":"integer"}})");
    const std::string text = Object(
        "",
        R"("pose":)" + pose +
            R"(,"billboard":{"type":"boolean"},"font_size":{"type":"number"},"scale_invariant":{"type":"boolean"},"color":)" +
            c + R"(,"text":{"type":"string"})");
    const std::string any_list = R"({"type":"array"})";
    const std::string entity = Object(
        "",
        R"("timestamp":)" + t +
            R"(,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":)" + t +
            R"(,"frame_locked":{"type":"boolean"},"metadata":)" +
            Array(
                R"({"type":"object","properties":{"key":{"type":"string"},"value":{"type":"string"}}})") +
            R"(,"arrows":)" + any_list + R"(,"cubes":)" + Array(cube) + R"(,"spheres":)" +
            any_list + R"(,"cylinders":)" + any_list + R"(,"lines":)" + Array(line) +
            R"(,"triangles":)" + any_list + R"(,"texts":)" + Array(text) + R"(,"models":)" +
            any_list);
    const std::string deletion =
        Object("", R"("timestamp":)" + t + R"(,"type":{"type":"integer"},"id":{"type":"string"})");
    scene_update = Object("foxglove.SceneUpdate",
                          R"("deletions":)" + Array(deletion) + R"(,"entities":)" + Array(entity));
    point_cloud = Object(
        "foxglove.PointCloud",
        R"("timestamp":)" + t + R"(,"frame_id":{"type":"string"},"pose":)" + pose +
            R"(,"point_stride":{"type":"integer"},"fields":)" +
            Array(
                R"({"type":"object","properties":{"name":{"type":"string"},"offset":{"type":"integer"},"type":{"type":"integer"}}})") +
            R"(,"data":{"type":"string","contentEncoding":"base64"})");
  }
};

const SceneSchemas& Schemas() {
  static const SceneSchemas* const schemas = new SceneSchemas();
  return *schemas;
}

}  // namespace

std::string_view FoxgloveSceneSchema(std::string_view schema_name) {
  if (schema_name == "foxglove.SceneUpdate") return Schemas().scene_update;
  if (schema_name == "foxglove.PointCloud") return Schemas().point_cloud;
  return {};
}

std::string WallsSceneJson(std::span<const mapping::Wall> walls, double stamp_s) {
  json entities = json::array();
  for (const mapping::Wall& wall : walls) {
    const Eigen::Vector2d d = wall.b - wall.a;
    const Eigen::Vector2d mid = 0.5 * (wall.a + wall.b);
    json e = Entity("wall_" + std::to_string(wall.id), stamp_s);
    e["cubes"].push_back(
        {{"pose", PoseJson(mid.x(), mid.y(), kWallHeight / 2, std::atan2(d.y(), d.x()))},
         {"size", Vec3(d.norm(), kWallThickness, kWallHeight)},
         {"color", WallColor(wall.type)}});
    char confidence[16];
    std::snprintf(confidence, sizeof confidence, "%.2f", wall.confidence);
    e["metadata"] = json::array(
        {{{"key", "type"}, {"value", wall.type}}, {{"key", "confidence"}, {"value", confidence}}});
    entities.push_back(std::move(e));
  }
  return SceneUpdate(std::move(entities), stamp_s);
}

std::string RoomsSceneJson(const mapping::Topology& topology, double stamp_s) {
  json entities = json::array();
  for (const mapping::Space& space : topology.spaces) {
    if (space.polygon.size() < 3) continue;  // Nothing to draw (a space of a partial map).
    const bool room = space.kind == mapping::SpaceKind::kRoom;
    const json color = room ? Rgba(0.20, 0.60, 1.00, 1.0) : Rgba(1.00, 0.70, 0.20, 1.0);
    json e = Entity("room_" + std::to_string(space.id), stamp_s);
    json points = json::array();
    for (const Eigen::Vector2d& p : space.polygon) points.push_back(Vec3(p.x(), p.y(), 0.02));
    e["lines"].push_back({{"type", 1},  // LINE_LOOP
                          {"pose", PoseJson(0, 0, 0, 0)},
                          {"thickness", 2.0},
                          {"scale_invariant", true},
                          {"points", std::move(points)},
                          {"color", color},
                          {"colors", json::array()},
                          {"indices", json::array()}});
    e["texts"].push_back(
        Text(space.centroid.x(), space.centroid.y(), 0.5, space.label, Rgba(1, 1, 1, 1)));
    char area[16];
    std::snprintf(area, sizeof area, "%.1f", space.area_m2);
    e["metadata"] = json::array({{{"key", "kind"}, {"value", mapping::SpaceKindName(space.kind)}},
                                 {{"key", "area_m2"}, {"value", area}}});
    entities.push_back(std::move(e));
  }
  return SceneUpdate(std::move(entities), stamp_s);
}

std::string ObjectsSceneJson(std::span<const StationObject> objects, double stamp_s) {
  json entities = json::array();
  for (const StationObject& o : objects) {
    const FusedObject& f = o.object;
    const std::string name = f.best_class >= 0 && f.best_class < kNumObjectClasses
                                 ? std::string(kObjectClassNames[static_cast<size_t>(f.best_class)])
                                 : std::string("unknown");
    json e = Entity("object_" + std::to_string(o.id), stamp_s);
    const double alpha = f.confirmed ? 0.8 : 0.4;
    e["cubes"].push_back({{"pose", PoseJson(f.position.x(), f.position.y(), f.height / 2, f.yaw)},
                          {"size", Vec3(2 * f.half.x(), 2 * f.half.y(), f.height)},
                          {"color", Rgba(0.30, 0.85, 0.40, alpha)}});
    char label[64];
    std::snprintf(label, sizeof label, "%s %.2f", name.c_str(), f.confidence);
    e["texts"].push_back(
        Text(f.position.x(), f.position.y(), f.height + 0.2, label, Rgba(1, 1, 1, 1)));
    e["metadata"] = json::array({{{"key", "class"}, {"value", name}},
                                 {{"key", "confirmed"}, {"value", f.confirmed ? "true" : "false"}},
                                 {{"key", "views"}, {"value", std::to_string(f.views)}}});
    entities.push_back(std::move(e));
  }
  return SceneUpdate(std::move(entities), stamp_s);
}

std::string Map3dPointCloudJson(std::span<const mapping::ColorVoxelPoint> points, double stamp_s,
                                size_t max_points) {
  constexpr size_t kStride = 16;  // x y z float32, r g b a uint8.
  const size_t step = max_points == 0
                          ? points.size() + 1
                          : std::max<size_t>(1, (points.size() + max_points - 1) / max_points);
  std::string data;
  data.reserve((points.size() / step + 1) * kStride);
  for (size_t i = 0; i < points.size(); i += step) {
    const mapping::ColorVoxelPoint& p = points[i];
    char record[kStride];
    const float xyz[3] = {p.position.x(), p.position.y(), p.position.z()};
    std::memcpy(record, xyz, sizeof xyz);  // Little-endian on every target.
    record[12] = static_cast<char>(p.r);
    record[13] = static_cast<char>(p.g);
    record[14] = static_cast<char>(p.b);
    record[15] = static_cast<char>(255);
    data.append(record, kStride);
  }
  constexpr int kUint8 = 1, kFloat32 = 7;  // foxglove.NumericType.
  json fields = json::array();
  int offset = 0;
  for (const char* axis : {"x", "y", "z"}) {
    fields.push_back({{"name", axis}, {"offset", offset}, {"type", kFloat32}});
    offset += 4;
  }
  for (const char* channel : {"red", "green", "blue", "alpha"}) {
    fields.push_back({{"name", channel}, {"offset", offset++}, {"type", kUint8}});
  }
  return DumpJson({{"timestamp", TimeJson(stamp_s)},
                   {"frame_id", kFoxgloveFrame},
                   {"pose", PoseJson(0, 0, 0, 0)},
                   {"point_stride", kStride},
                   {"fields", std::move(fields)},
                   {"data", Base64(data)}});
}

FoxgloveScene::FoxgloveScene(FoxgloveHub& hub, const GroundStation& station,
                             FoxgloveSceneOptions options)
    : hub_(hub), station_(station), options_(options) {}

void FoxgloveScene::Start() {
  for (std::string_view topic : {kSceneWallsTopic, kSceneRoomsTopic, kSceneObjectsTopic}) {
    hub_.Advertise(topic, "foxglove.SceneUpdate");
  }
  hub_.Advertise(kMap3dTopic, "foxglove.PointCloud");
  thread_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(mu_);
    while (!cv_.wait_for(lock, options_.period, [this] { return stop_; })) {
      lock.unlock();
      Step();
      lock.lock();
    }
  });
}

void FoxgloveScene::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FoxgloveScene::Step() {
  if (const std::optional<int64_t> live = station_.live_mission(); live && live != mission_) {
    mission_ = live;  // A new mission: everything is new.
    walls_computed_.reset();
    rooms_version_ = objects_version_ = 0;
    map3d_inserted_ = 0;
    map3d_rebuilds_ = -1;
  }
  if (!mission_) return;
  const int64_t mission = *mission_;
  const double now = ToSeconds(station_.mission_now());
  if (hub_.Subscribed(kSceneWallsTopic)) {
    Result<std::shared_ptr<const MissionWalls>> walls = station_.Walls(mission);
    if (walls.ok() && walls_computed_ != (*walls)->computed) {
      walls_computed_ = (*walls)->computed;
      hub_.Publish(kSceneWallsTopic, "foxglove.SceneUpdate", NowNs(),
                   WallsSceneJson((*walls)->result.walls, now));
    }
  }
  if (hub_.Subscribed(kSceneRoomsTopic)) {
    Result<std::shared_ptr<const TopologySnapshot>> rooms = station_.MissionTopology(mission);
    if (rooms.ok() && (*rooms)->version != rooms_version_) {
      rooms_version_ = (*rooms)->version;
      hub_.Publish(kSceneRoomsTopic, "foxglove.SceneUpdate", NowNs(),
                   RoomsSceneJson((*rooms)->topology, now));
    }
  }
  if (hub_.Subscribed(kSceneObjectsTopic)) {
    const uint64_t version = station_.ObjectsVersion(mission);
    if (version != 0 && version != objects_version_) {
      Result<ObjectsSnapshot> objects = station_.Objects(mission);
      if (objects.ok()) {
        objects_version_ = objects->version;
        hub_.Publish(kSceneObjectsTopic, "foxglove.SceneUpdate", NowNs(),
                     ObjectsSceneJson(objects->objects, now));
      }
    }
  }
  if (hub_.Subscribed(kMap3dTopic)) {
    const std::optional<StationMap3dStats> stats = station_.Map3dStats(mission);
    if (stats && stats->keyframes > 0 &&
        (stats->keyframes != map3d_inserted_ || stats->rebuilds != map3d_rebuilds_)) {
      Result<std::vector<mapping::ColorVoxelPoint>> points = station_.Map3dPoints(mission);
      if (points.ok()) {
        map3d_inserted_ = stats->keyframes;
        map3d_rebuilds_ = stats->rebuilds;
        hub_.Publish(kMap3dTopic, "foxglove.PointCloud", NowNs(),
                     Map3dPointCloudJson(*points, now, options_.max_points));
      }
    }
  }
}

}  // namespace cartomatic::gcs
