#include "gcs_server/http/json_views.h"

#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "gcs_server/fleet/tile_frame.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;
using std::chrono::microseconds;
using std::chrono::milliseconds;

std::set<std::string> Keys(const json& object) {
  std::set<std::string> keys;
  for (const auto& [key, value] : object.items()) keys.insert(key);
  return keys;
}

MissionInfo Finished() {
  MissionInfo m;
  m.id = 3;
  m.state = MissionState::kFinished;
  m.robots = {0, 1, 2, 3, 4};
  m.time_limit = std::chrono::seconds(1800);
  m.strategy = "minpos";
  m.created = Time(milliseconds(1797000000000));
  m.started = Time(microseconds(12500000));
  m.ended = Time(microseconds(96750000));
  m.elapsed = microseconds(84250000);
  m.end = MissionEnd::kTimeLimit;
  m.explored_m2 = 231.5;
  m.coverage = 0.5;
  return m;
}

// docs/api.md "Mission" and web/src/types.ts `Mission`, byte for byte.
TEST(JsonViewsTest, MissionIsTheApiMission) {
  EXPECT_EQ(
      MissionJson(Finished()).dump(),
      R"({"adopted_t":null,"coverage":0.5,"created_wall_ms":1797000000000,"elapsed_s":84.25,)"
      R"("end_reason":"time_limit","ended_t":96.75,"explored_m2":231.5,"id":3,)"
      R"("keyframes":null,"map_optimization":null,"rgbd_keyframes":null,"robots":[0,1,2,3,4],)"
      R"("started_t":12.5,)"
      R"("state":"finished","strategy":"minpos","time_limit_s":1800.0})");
  MissionInfo optimized = Finished();
  MapOptimization o;
  o.keyframes = 2571;
  o.closures = 1712;
  o.inter_robot_closures = 1409;
  o.optimizations = 61;
  o.last_t = Time(microseconds(507300000));
  o.last_wall = Time(milliseconds(1797000512345));
  o.last_solve_ms = 135.3;
  o.max_solve_ms = 330.3;
  o.last_rebuild_ms = 2730.5;
  o.submap_mb = 255.96;
  o.peak_submap_mb = 259.4;
  o.submap_releases = 312;
  o.final = true;
  optimized.optimization = o;
  EXPECT_EQ(MissionJson(optimized)["map_optimization"].dump(),
            R"({"closures":1712,"final":true,"inter_robot_closures":1409,"keyframes":2571,)"
            R"("last_rebuild_ms":2730.5,"last_solve_ms":135.3,"last_t":507.3,)"
            R"("last_wall_ms":1797000512345,"max_solve_ms":330.3,"optimizations":61,)"
            R"("peak_submap_mb":259.4,"queued":0,"submap_mb":255.96,"submap_releases":312})");
  MissionInfo adopted = Finished();
  adopted.adopted = Time(microseconds(40250000));  // A station that started late.
  EXPECT_EQ(MissionJson(adopted)["adopted_t"], 40.25);
  MissionInfo no_rgbd = Finished();  // Issue 14 §4: followed, no RGB-D keyframe.
  no_rgbd.rgbd_keyframes = 0;
  EXPECT_EQ(MissionJson(no_rgbd)["rgbd_keyframes"], 0);
  MissionInfo counted = Finished();
  counted.keyframes = {KeyframeCount{0, 12, 12, 0}, KeyframeCount{1, 9, 7, 2}};
  counted.map_keyframes = 19;
  EXPECT_EQ(MissionJson(counted)["keyframes"].dump(),
            R"({"complete":false,"final_map":false,"in_map":19,"refused":0,"robots":[)"
            R"({"missing":0,"recorded":12,"robot":0,"stored":12},)"
            R"({"missing":2,"recorded":9,"robot":1,"stored":7}]})");
  counted.keyframes[1] = KeyframeCount{1, 9, 9, 0};
  counted.final_map = true;
  EXPECT_EQ(MissionJson(counted)["keyframes"]["final_map"], true);
  MissionInfo running;
  running.id = 4;
  const json j = MissionJson(running);
  EXPECT_EQ(j["state"], "running");
  EXPECT_TRUE(j["started_t"].is_null());
  EXPECT_TRUE(j["ended_t"].is_null());
  EXPECT_TRUE(j["end_reason"].is_null());
  EXPECT_TRUE(j["coverage"].is_null());
  EXPECT_EQ(j["elapsed_s"], 0.0);
  running.end = MissionEnd::kServerRestart;
  EXPECT_EQ(MissionJson(running)["end_reason"], "server_restart");
  EXPECT_EQ(MissionsJson({Finished(), running})["missions"].size(), 2u);
}

// docs/api.md's example event.
EventRow Alert() {
  return EventRow{.id = 17,
                  .mission = 3,
                  .wall_ms = 1797000012345,
                  .t = 96.0,
                  .kind = "alert",
                  .severity = "warning",
                  .robot = 2,
                  .who = "system",
                  .message = "robot 2 stuck: no path home"};
}

// docs/api.md "Event": events.json has no "mission"; the live message does.
TEST(JsonViewsTest, EventsAsStoredAndAsLiveMessages) {
  EXPECT_EQ(EventJson(Alert()).dump(),
            R"({"id":17,"kind":"alert","message":"robot 2 stuck: no path home","robot":2,)"
            R"("severity":"warning","t":96.0,"wall_ms":1797000012345,"who":"system"})");
  EventRow fleet_wide = Alert();
  fleet_wide.robot.reset();
  EXPECT_TRUE(EventJson(fleet_wide)["robot"].is_null());

  const json live = json::parse(LiveMessageText(Alert()));
  EXPECT_EQ(live["type"], "event");
  EXPECT_EQ(live["event"]["mission"], 3);
  EXPECT_EQ(live["event"]["message"], "robot 2 stuck: no path home");
}

TEST(JsonViewsTest, MissionCoverageAndFrontierMessages) {
  const json mission = json::parse(LiveMessageText(Finished()));
  EXPECT_EQ(Keys(mission), (std::set<std::string>{"type", "mission"}));
  EXPECT_EQ(mission["type"], "mission");
  EXPECT_EQ(mission["mission"], MissionJson(Finished()));

  CoverageRow sample{3, 96.0, 84.0, 231.5, std::nullopt};
  EXPECT_EQ(LiveMessageText(sample),
            R"({"elapsed_s":84.0,"explored_m2":231.5,"fraction":null,"t":96.0,"type":"coverage"})");
  sample.fraction = 0.25;
  EXPECT_EQ(json::parse(LiveMessageText(sample))["fraction"], 0.25);

  const FrontierUpdate frontiers{Time(microseconds(96000000)), {{1.004, -2.5}, {3.0, 4.0}}};
  const json f = json::parse(LiveMessageText(frontiers));
  EXPECT_EQ(f["type"], "frontiers");
  EXPECT_EQ(f["t"], 96.0);
  ASSERT_EQ(f["points"].size(), 2u);
  EXPECT_DOUBLE_EQ(f["points"][0][0].get<double>(), 1.0) << "centimetres";
  EXPECT_DOUBLE_EQ(f["points"][0][1].get<double>(), -2.5);
}

FleetState OneRobotFleet() {
  FleetRobot robot;
  RobotStatus& s = robot.status;
  s.robot = 2;
  s.stamp = Time(microseconds(96400000));
  s.pose = Pose2(1.23456, -3.4, 0.5);
  s.linear_velocity = 0.31;
  s.state_of_charge = 0.87;
  s.mode = RobotMode::kExploring;
  s.target = Eigen::Vector2d(4.0, 5.5);
  s.path = {{1.0004, 2.0}, {3.0, 4.0}};
  s.distance = 41.234;
  s.frontiers = 12;
  s.detail = "exploring";
  robot.since_seen = microseconds(123000);
  robot.detail = "exploring";
  FleetState fleet;
  fleet.t = Time(microseconds(96400000));
  fleet.wall = Time(milliseconds(1797000012345));
  fleet.robots.push_back(robot);
  fleet.dropped_samples = 4;
  return fleet;
}

// docs/api.md "fleet" and web/src/types.ts `Fleet` / `RobotState`.
TEST(JsonViewsTest, FleetIsTheApiFleet) {
  FleetState fleet = OneRobotFleet();
  json j = FleetJson(fleet);
  EXPECT_EQ(Keys(j), (std::set<std::string>{"t", "wall_ms", "mission", "robots", "dropped_samples",
                                            "store", "placement"}));
  EXPECT_TRUE(j["placement"].is_null());
  EXPECT_EQ(j["t"], 96.4);
  EXPECT_EQ(j["wall_ms"], 1797000012345);
  EXPECT_TRUE(j["mission"].is_null());
  EXPECT_EQ(j["dropped_samples"], 4);
  // Issue 18 §7: the store's health (a full disk) for the dashboard's banner.
  EXPECT_EQ(j["store"], json::parse(R"({"writable": true, "reason": "", "waiting_rows": 0,
                                       "failed_rows": 0, "blocked_since_ms": null})"));
  ASSERT_EQ(j["robots"].size(), 1u);
  const json& r = j["robots"][0];
  EXPECT_EQ(Keys(r), (std::set<std::string>{"id", "x", "y", "theta", "v", "w", "battery", "mode",
                                            "alive", "last_seen_s", "target", "path", "distance",
                                            "frontiers", "localisation", "localisation_quality",
                                            "detail", "calibration", "calibration_residual"}))
      << "no truth without ground truth";
  EXPECT_EQ(r["calibration"], "none");
  EXPECT_EQ(r["calibration_residual"], 0.0);
  EXPECT_EQ(r["id"], 2);
  EXPECT_DOUBLE_EQ(r["x"].get<double>(), 1.235) << "millimetres";
  EXPECT_DOUBLE_EQ(r["y"].get<double>(), -3.4);
  EXPECT_EQ(r["mode"], "exploring");
  EXPECT_EQ(r["localisation"], "ok");
  EXPECT_DOUBLE_EQ(r["localisation_quality"].get<double>(), 1.0);
  EXPECT_EQ(r["alive"], true);
  EXPECT_DOUBLE_EQ(r["last_seen_s"].get<double>(), 0.12) << "centiseconds";
  EXPECT_EQ(r["target"], json::array({4.0, 5.5}));
  EXPECT_DOUBLE_EQ(r["path"][0][0].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(r["distance"].get<double>(), 41.23);
  EXPECT_EQ(r["frontiers"], 12);

  fleet.robots[0].status.calibration = CalibrationState::kRefused;
  EXPECT_EQ(FleetJson(fleet)["robots"][0]["calibration"], "refused");
  fleet.robots[0].status.calibration = CalibrationState::kOk;
  fleet.robots[0].status.calibration_residual = 0.004321;
  EXPECT_DOUBLE_EQ(FleetJson(fleet)["robots"][0]["calibration_residual"].get<double>(), 0.0043);
  fleet.robots[0].status.target.reset();
  fleet.robots[0].alive = false;
  fleet.robots[0].detail = "RobotState has no live writer (node gone)";
  fleet.robots[0].truth = Pose2(1.0, 2.0, 0.25);
  fleet.mission = Finished();
  j = FleetJson(fleet);
  EXPECT_TRUE(j["robots"][0]["target"].is_null());
  EXPECT_EQ(j["robots"][0]["alive"], false);
  EXPECT_EQ(j["robots"][0]["detail"], "RobotState has no live writer (node gone)");
  EXPECT_EQ(j["robots"][0]["truth"], json::array({1.0, 2.0, 0.25}));
  EXPECT_EQ(j["mission"]["id"], 3);

  json message = json::parse(FleetMessage(fleet));
  EXPECT_EQ(message["type"], "fleet");
  message.erase("type");
  EXPECT_EQ(message, j) << "the fleet message is GET /api/v1/fleet with a type";
}

mapping::VersionedTile Tile(int tx, uint64_t version) {
  mapping::VersionedTile v;
  v.tile.key = {tx, 0};
  v.tile.version = version;
  v.tile.cells.fill(static_cast<uint8_t>(version));
  v.t = 1.5;
  return v;
}

TEST(JsonViewsTest, SnapshotIsHelloThenOneFramePerBatchThenFleet) {
  SubscriptionState state;
  state.mission = Finished();
  state.tiles = {{Tile(0, 1), Tile(1, 2)}, {Tile(2, 3)}};
  state.fleet = OneRobotFleet();
  state.wall = Time(milliseconds(1797000099999));
  const LiveSnapshot snapshot = SnapshotOf(state);
  EXPECT_EQ(snapshot.mission, std::optional<int64_t>(3));
  const json hello = json::parse(snapshot.hello);
  EXPECT_EQ(Keys(hello), (std::set<std::string>{"type", "mission", "server_wall_ms"}));
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["mission"], MissionJson(Finished()));
  EXPECT_EQ(hello["server_wall_ms"], 1797000099999);
  ASSERT_EQ(snapshot.tile_frames.size(), 2u);
  Result<DecodedTileFrame> first = DecodeTileFrame(snapshot.tile_frames[0]);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->mission, 3u);
  ASSERT_EQ(first->tiles.size(), 2u);
  EXPECT_EQ(first->tiles[1].tile.version, 2u);
  EXPECT_EQ(first->tiles[1].tile.key.tx, 1);
  EXPECT_EQ(first->tiles[1].tile.cells[0], 2);
  ASSERT_TRUE(snapshot.fleet);
  EXPECT_EQ(json::parse(*snapshot.fleet)["type"], "fleet");

  // No mission yet: "mission": null, tiles of any mission follow.
  const LiveSnapshot empty = SnapshotOf(SubscriptionState{});
  EXPECT_FALSE(empty.mission);
  EXPECT_TRUE(json::parse(empty.hello)["mission"].is_null());
  EXPECT_TRUE(empty.tile_frames.empty());
  EXPECT_FALSE(empty.fleet);
}

}  // namespace
}  // namespace cartomatic::gcs
