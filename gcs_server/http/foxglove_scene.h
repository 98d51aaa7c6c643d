// The mission's 3D products on the Foxglove endpoint (issue 19 §1, docs/api.md
// "Foxglove WebSocket"): the walls, rooms and objects as scene entities
// (foxglove.SceneUpdate) and the coloured 3D map as a point cloud
// (foxglove.PointCloud: a SceneEntity has no point primitive, and one cube
// per voxel would be ~50x the bytes), all in the frame "map":
//
//   /scene/walls    one entity per wall ("wall_ID"): a cube along the wall,
//                   kWallThickness x kWallHeight, coloured by its type
//                   (plaster, brick, glass, unknown), type and confidence as
//                   metadata
//   /scene/rooms    one entity per space with an outline ("room_ID"; a space
//                   of fewer than 3 outline points is left out): a line
//                   loop and its label ("room 3", "corridor 1") as a text
//   /scene/objects  one entity per fused object ("object_ID"): its footprint
//                   x height as a cube and "class confidence" as a text
//   /map3d          the voxel map's points (x, y, z float32; red, green,
//                   blue, alpha uint8), at most max_points of them
//
// Every SceneUpdate first deletes all of the channel's entities, then sends
// the whole set: each message stands alone (a late subscriber gets the
// latest message, which is the whole scene). Written from the message
// definitions of foxglove/schemas (SceneUpdate, SceneEntity,
// SceneEntityDeletion, CubePrimitive, LinePrimitive, TextPrimitive,
// PointCloud, PackedElementField).
//
// FoxgloveScene publishes them from its own thread (walls, rooms and the 3D
// map are computed on request and take milliseconds to seconds: never on the
// station's loop, which publishes the fleet state), only to subscribed
// channels, and only when the product's version changed.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SCENE_H_
#define CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SCENE_H_

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "gcs_server/http/foxglove_hub.h"
#include "gcs_server/station/ground_station.h"
#include "shared/mapping/color_map3d.h"
#include "shared/mapping/topology.h"
#include "shared/mapping/walls.h"

namespace cartomatic::gcs {

inline constexpr std::string_view kSceneWallsTopic = "/scene/walls";
inline constexpr std::string_view kSceneRoomsTopic = "/scene/rooms";
inline constexpr std::string_view kSceneObjectsTopic = "/scene/objects";
inline constexpr std::string_view kMap3dTopic = "/map3d";
inline constexpr double kWallThickness = 0.1;  // m, drawn (the walls are lines).
inline constexpr double kWallHeight = 2.5;     // m, drawn.

// The JSON Schema of foxglove.SceneUpdate / foxglove.PointCloud (empty for
// another name); FoxgloveSchema() answers these names with it.
std::string_view FoxgloveSceneSchema(std::string_view schema_name);

// foxglove.SceneUpdate messages; `stamp_s` is the mission clock (s).
std::string WallsSceneJson(std::span<const mapping::Wall> walls, double stamp_s);
std::string RoomsSceneJson(const mapping::Topology& topology, double stamp_s);
std::string ObjectsSceneJson(std::span<const StationObject> objects, double stamp_s);
// foxglove.PointCloud of at most `max_points` points (every k-th when more).
std::string Map3dPointCloudJson(std::span<const mapping::ColorVoxelPoint> points, double stamp_s,
                                size_t max_points);

struct FoxgloveSceneOptions {
  std::chrono::milliseconds period{2000};  // Between two looks at the products.
  size_t max_points = 100000;              // Of /map3d.
};

// Thread-safe: Start() once, Stop() (or the destructor) joins the thread.
class FoxgloveScene {
 public:
  // Both borrowed; they must outlive this.
  FoxgloveScene(FoxgloveHub& hub, const GroundStation& station, FoxgloveSceneOptions options = {});
  ~FoxgloveScene() { Stop(); }
  FoxgloveScene(const FoxgloveScene&) = delete;
  FoxgloveScene& operator=(const FoxgloveScene&) = delete;

  // Advertises the four channels (so that a client can subscribe before
  // there is anything to show), then looks every `period`.
  void Start();
  void Stop();
  // One look: for the live mission (or the last one seen live, whose final
  // products are published once more), each subscribed channel whose
  // product changed. Exposed for tests.
  void Step();

 private:
  FoxgloveHub& hub_;
  const GroundStation& station_;
  const FoxgloveSceneOptions options_;
  std::optional<int64_t> mission_;  // The last mission seen live (Step's thread only).
  // What was last published per channel (Step's thread only).
  std::optional<Time> walls_computed_;  // MissionWalls::computed.
  uint64_t rooms_version_ = 0;
  uint64_t objects_version_ = 0;
  size_t map3d_inserted_ = 0;
  int map3d_rebuilds_ = -1;

  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;  // Guarded by mu_.
  std::thread thread_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SCENE_H_
