// The Foxglove scene channels' messages (foxglove_scene.h) and the hub's
// advertise-without-message, socket-free; part of gcs_http_foxglove_test. The
// real client decodes them in tests/e2e/foxglove_e2e.mjs.
#include "gcs_server/http/foxglove_scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcs_server/http/foxglove_hub.h"
#include "gcs_server/http/foxglove_protocol.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

std::string Unbase64(const std::string& text) {
  static const std::string kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    bits = (bits << 6) | static_cast<uint32_t>(kAlphabet.find(c));
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<char>((bits >> count) & 0xff));
    }
  }
  return out;
}

double Yaw(const json& pose) {
  return 2 *
         std::atan2(pose["orientation"]["z"].get<double>(), pose["orientation"]["w"].get<double>());
}

TEST(FoxgloveSceneTest, SchemasAreAdvertisedForTheSceneTypes) {
  for (const char* name : {"foxglove.SceneUpdate", "foxglove.PointCloud"}) {
    const std::string_view schema = FoxgloveSchema(name);
    ASSERT_FALSE(schema.empty()) << name;
    EXPECT_EQ(json::parse(schema)["title"], name);
  }
}

TEST(FoxgloveSceneTest, AWallIsACubeAlongItColouredByItsType) {
  mapping::Wall a;
  a.id = 4;
  a.a = {1.0, 1.0};
  a.b = {4.0, 1.0};
  a.type = "brick";
  a.confidence = 0.8;
  mapping::Wall b;
  b.id = 9;
  b.a = {2.0, 0.0};
  b.b = {2.0, 2.0};
  b.type = "glass";
  const json update = json::parse(WallsSceneJson(std::vector<mapping::Wall>{a, b}, 12.5));
  ASSERT_EQ(update["deletions"].size(), 1u);
  EXPECT_EQ(update["deletions"][0]["type"], 1);  // ALL: each update is the whole set.
  ASSERT_EQ(update["entities"].size(), 2u);
  const json& wall = update["entities"][0];
  EXPECT_EQ(wall["id"], "wall_4");
  EXPECT_EQ(wall["frame_id"], "map");
  EXPECT_EQ(wall["timestamp"]["sec"], 12);
  EXPECT_EQ(wall["timestamp"]["nsec"], 500000000);
  ASSERT_EQ(wall["cubes"].size(), 1u);
  const json& cube = wall["cubes"][0];
  EXPECT_DOUBLE_EQ(cube["pose"]["position"]["x"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(cube["pose"]["position"]["y"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(cube["size"]["x"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(cube["size"]["z"].get<double>(), kWallHeight);
  EXPECT_NEAR(Yaw(update["entities"][1]["cubes"][0]["pose"]), M_PI / 2, 1e-9);
  EXPECT_NE(cube["color"], update["entities"][1]["cubes"][0]["color"]);
  EXPECT_EQ(wall["metadata"][0]["value"], "brick");
  EXPECT_EQ(wall["metadata"][1]["value"], "0.80");
  for (const char* list : {"arrows", "spheres", "lines", "texts", "models"}) {
    EXPECT_TRUE(wall[list].is_array()) << list;
  }
}

TEST(FoxgloveSceneTest, ARoomIsItsOutlineAsALineLoopAndItsLabel) {
  mapping::Topology topology;
  mapping::Space room;
  room.id = 3;
  room.kind = mapping::SpaceKind::kCorridor;
  room.polygon = {{0, 0}, {5, 0}, {5, 2}, {0, 2}};
  room.centroid = {2.5, 1.0};
  room.area_m2 = 10.0;
  room.label = "corridor 1";
  topology.spaces.push_back(room);
  const json update = json::parse(RoomsSceneJson(topology, 1.0));
  ASSERT_EQ(update["entities"].size(), 1u);
  const json& e = update["entities"][0];
  EXPECT_EQ(e["id"], "room_3");
  ASSERT_EQ(e["lines"].size(), 1u);
  EXPECT_EQ(e["lines"][0]["type"], 1);  // LINE_LOOP
  ASSERT_EQ(e["lines"][0]["points"].size(), 4u);
  EXPECT_EQ(e["lines"][0]["points"][1]["x"], 5.0);
  ASSERT_EQ(e["texts"].size(), 1u);
  EXPECT_EQ(e["texts"][0]["text"], "corridor 1");
  EXPECT_EQ(e["texts"][0]["pose"]["position"]["x"], 2.5);
  EXPECT_EQ(e["metadata"][0]["value"], "corridor");
}

TEST(FoxgloveSceneTest, AnObjectIsItsFootprintTimesHeightWithItsClass) {
  StationObject o;
  o.id = 7;
  o.object.position = {3.0, 4.0};
  o.object.half = {0.25, 0.5};
  o.object.height = 0.9;
  o.object.yaw = 0.3;
  o.object.best_class = 1;  // table
  o.object.confidence = 0.93;
  o.object.confirmed = true;
  const json update = json::parse(ObjectsSceneJson(std::vector<StationObject>{o}, 2.0));
  ASSERT_EQ(update["entities"].size(), 1u);
  const json& e = update["entities"][0];
  EXPECT_EQ(e["id"], "object_7");
  const json& cube = e["cubes"][0];
  EXPECT_DOUBLE_EQ(cube["size"]["x"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(cube["size"]["y"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(cube["size"]["z"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(cube["pose"]["position"]["z"].get<double>(), 0.45);
  EXPECT_NEAR(Yaw(cube["pose"]), 0.3, 1e-9);
  EXPECT_EQ(e["texts"][0]["text"], "table 0.93");
  EXPECT_EQ(e["metadata"][0]["value"], "table");
}

TEST(FoxgloveSceneTest, ThePointCloudPacksXyzAndColourAndKeepsAtMostMaxPoints) {
  std::vector<mapping::ColorVoxelPoint> points(5);
  for (int i = 0; i < 5; ++i) {
    points[i].position = {static_cast<float>(i), 0.5f, 1.25f};
    points[i].r = static_cast<uint8_t>(10 * i);
    points[i].g = 20;
    points[i].b = 30;
  }
  const json all = json::parse(Map3dPointCloudJson(points, 0.0, 100));
  EXPECT_EQ(all["point_stride"], 16);
  EXPECT_EQ(all["fields"].size(), 7u);
  EXPECT_EQ(all["fields"][3]["name"], "red");
  EXPECT_EQ(all["fields"][3]["offset"], 12);
  const std::string data = Unbase64(all["data"]);
  ASSERT_EQ(data.size(), 5u * 16);
  float xyz[3];
  std::memcpy(xyz, data.data() + 3 * 16, sizeof xyz);
  EXPECT_EQ(xyz[0], 3.0f);
  EXPECT_EQ(xyz[1], 0.5f);
  EXPECT_EQ(xyz[2], 1.25f);
  EXPECT_EQ(static_cast<uint8_t>(data[3 * 16 + 12]), 30);
  EXPECT_EQ(static_cast<uint8_t>(data[3 * 16 + 15]), 255);
  const json capped = json::parse(Map3dPointCloudJson(points, 0.0, 2));
  EXPECT_EQ(Unbase64(capped["data"]).size(), 2u * 16);
}

class WantsAllSink : public FoxgloveSink {
 public:
  void DeliverAdvertise(std::shared_ptr<const std::string> text) override {
    advertised.push_back(*text);
  }
  void DeliverMessage(const FoxgloveMessage&) override { ++messages; }
  bool Wants(uint32_t channel) const override { return channel == wanted; }
  uint32_t wanted = 0;
  std::vector<std::string> advertised;
  int messages = 0;
};

TEST(FoxgloveSceneTest, TheHubAdvertisesAChannelBeforeItsFirstMessage) {
  FoxgloveHub hub;
  auto sink = std::make_shared<WantsAllSink>();
  hub.Join(sink);
  hub.Advertise(kSceneWallsTopic, "foxglove.SceneUpdate");
  hub.Advertise(kSceneWallsTopic, "foxglove.SceneUpdate");  // Once only.
  ASSERT_EQ(sink->advertised.size(), 1u);
  const json channel = json::parse(sink->advertised[0])["channels"][0];
  EXPECT_EQ(channel["topic"], "/scene/walls");
  EXPECT_EQ(channel["schemaName"], "foxglove.SceneUpdate");
  const uint32_t id = channel["id"];
  EXPECT_FALSE(hub.Latest(id).has_value());
  EXPECT_FALSE(hub.Subscribed(kSceneWallsTopic));
  EXPECT_FALSE(hub.Subscribed("/no/such/topic"));
  sink->wanted = id;
  EXPECT_TRUE(hub.Subscribed(kSceneWallsTopic));
  hub.Publish(kSceneWallsTopic, "foxglove.SceneUpdate", 1, "{}");
  EXPECT_EQ(sink->messages, 1);
  EXPECT_EQ(sink->advertised.size(), 1u);  // Publishing does not advertise it again.
}

}  // namespace
}  // namespace cartomatic::gcs
