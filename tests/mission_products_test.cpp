// Mission cases for the RGB-D products (issues 14, 16): the 3D map's points on
// the world's true surfaces and the objects of the world found, classified and
// placed. One executable with tests/mission_test.cpp (mission_fixture.h).
#include <gmock/gmock.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "robot/evaluation/surface_accuracy.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/objects.h"  // Issue 16: the class vocabulary.
#include "shared/io/file_util.h"
#include "shared/io/ply_writer.h"
#include "tests/mission_fixture.h"
#include "tests/scoring/objects_scoring.h"

namespace cartomatic {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace mission_test;  // NOLINT(build/namespaces): the cases' shared vocabulary.

// Issue 14 §4 "against true surfaces": 3 robots with the simulated Kinect on
// (decimated keyframes to the station), 40 s of mission: the bundle's
// map3d.ply loads and its points lie on the world's true surfaces (wall faces,
// floor, objects: World3D::DistanceToSurface of the same scenario). Domain 73.
TEST(MissionTest, RgbdMissionMapsPointsOnTheTrueSurfaces) {
  const std::string out = OutDir("rgbd_surfaces");
  fs::create_directories(out);
  const json scenario = {
      {"building",
       {{"rooms", 6}, {"length", 18.0}, {"resolution", 0.05}, {"seed", 3}, {"wall_cells", 3}}},
      {"robots", 3},
      {"speed", 0.0},
      {"seed", 1},
      {"time_limit_s", 900.0},
      {"strategy", "minpos"},
      {"rgbd", {{"rate_hz", 2}, {"width", 160}, {"height", 120}}}};
  const std::string path = out + "/../rgbd_surfaces_scenario.json";
  ASSERT_TRUE(io::WriteFileAtomically(path, scenario.dump(2)).ok());
  const MissionRun run = RunMission({"--scenario", path, "--abort-after", "40"}, out, Domain(73),
                                    std::chrono::seconds(300));
  ASSERT_TRUE(run.exit.has_value());
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const std::string bundle = run.summary["gcs"]["bundle"];
  const std::string ply_path = out + "/map3d.ply";
  Shell("unzip -p " + bundle + " '*/map3d.ply' > " + ply_path);
  Result<std::vector<io::ColoredPoint>> cloud = io::ReadPly(ply_path);
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString() << "\n" << run.log;
  ASSERT_GT(cloud->size(), 5000u) << "40 s of three robots' keyframes";

  Result<sim::Scenario> loaded = sim_dds::LoadScenarioFile(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  Result<sim_dds::LoadedScenario> world = sim_dds::LoadScenarioWorld(*loaded);
  ASSERT_TRUE(world.ok()) << world.status().ToString();
  ASSERT_NE(world->world3d, nullptr);
  std::vector<Eigen::Vector3f> points;
  for (const io::ColoredPoint& p : *cloud) points.emplace_back(p.x, p.y, p.z);
  const sim::World3D& w = *world->world3d;
  Result<evaluation::SurfaceAccuracy> a = evaluation::EvaluateSurfaceAccuracy(
      points, [&w](const Eigen::Vector3d& p, double cap) { return w.DistanceToSurface(p, cap); });
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  std::printf(
      "map3d.ply: %zu points, mean %.4f m, median %.4f m, p95 %.4f m, %.1f %% within 5 cm\n",
      a->points, a->mean, a->median, a->p95, 100.0 * a->fraction_within);
  // Measured 2026-12-20: 68 058 points, mean 11.1 mm, p95 41.0 mm, 99.1 % within 5 cm
  // (docs/benchmarks.md "Issue 14 leftovers").
  EXPECT_GE(a->fraction_within, 0.97) << run.log;
  EXPECT_LE(a->mean, 0.02);
  EXPECT_LE(a->p95, 0.05);
  ExpectNoOrphans(run.summary);
}

// Issue 16 §3-4 "a 3-robot mission writes objects.json that validates and
// whose objects match the world": 3 robots with the Kinect on and the
// detector loaded (bin/objects_model.yml, the build's model), the ground
// station fusing their ObjectDetection samples, aborted after 60 s of mission.
// The bundle's objects.json is checked field by field (docs/api.md
// "objects.json"), ids unique; each object is matched to the scenario's
// objects (within the object's footprint radius + 0.15 m): precision, no
// object twice, class and position of the matched; recall over the objects the
// robots' true poses (1 s apart) had in the camera's field of view within
// 4.3 m and unoccluded (an exact ray cast) from two places at least 0.5 m
// apart (as a confirmed object must be, docs/objects.md "Confirmation").
// Scored: the confirmed objects; tentative ones must validate too. Domain 77.
//
// In CTest since 2026-12-21 (mission_objects, domain 77). It was disabled while
// it failed about one run in two (objects3, objects4: confident false
// "cabinet"s near (6.2, 9.4) and a start-area chair listed twice, in some runs
// only). Since lockstep missions are reproducible (issue 17 §3) the mission
// is the same every run: 6 of 6 runs at load 1-21 gave 4 confirmed objects,
// all real, recall 4 of 4, class 1.000, position 0.063-0.068 m
// (docs/benchmarks.md "The 3-robot objects mission, reproducible").
TEST(MissionTest, ThreeRobotsFindTheObjectsOfTheWorld) {
  const std::string out = OutDir("objects");
  fs::create_directories(out);
  const json scenario = {
      {"building",
       {{"rooms", 6}, {"length", 18.0}, {"resolution", 0.05}, {"seed", 3}, {"wall_cells", 3}}},
      {"robots", 3},
      {"speed", 0.0},
      {"seed", 1},
      {"time_limit_s", 900.0},
      {"strategy", "minpos"},
      {"rgbd", {{"rate_hz", 2}, {"width", 160}, {"height", 120}}}};
  const std::string path = out + "/../objects_scenario.json";
  ASSERT_TRUE(io::WriteFileAtomically(path, scenario.dump(2)).ok());
  ASSERT_TRUE(fs::exists(BinDir() + "/objects_model.yml"))
      << "the build's object model (target objects_model) is missing";
  // CARTOMATIC_TEST_NODE_CONFIG (a minirex-node --config file): runs the case
  // with the node's object rules switched, e.g. {"objects": {"size_test":
  // false}}, to measure one rule's share (docs/objects.md "The rules' switches").
  std::vector<std::string> args = {"--scenario", path, "--abort-after", "60"};
  if (const char* config = std::getenv("CARTOMATIC_TEST_NODE_CONFIG"); config && *config) {
    args.insert(args.end(), {"--node-config", fs::absolute(config).string()});
    std::printf("node config %s\n", config);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const MissionRun run = RunMission(args, out, Domain(77), std::chrono::seconds(300));
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(run.exit.has_value());
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const std::string bundle = run.summary["gcs"]["bundle"];
  const json doc = json::parse(Shell("unzip -p " + bundle + " '*/objects.json'"), nullptr, false);
  ASSERT_TRUE(doc.is_object()) << "objects.json is not in the bundle or not JSON\n" << run.log;
  const std::string listing = Shell("unzip -l " + bundle);

  // It validates (docs/api.md "objects.json").
  EXPECT_EQ(doc["frame"], "mission");
  ASSERT_TRUE(doc["objects"].is_array());
  ASSERT_TRUE(doc["stats"].is_object());
  EXPECT_GT(doc["stats"]["detections"].get<int>(), 0) << "no detection reached the station";
  std::set<int> ids;
  for (const json& o : doc["objects"]) {
    const int id = o["id"].get<int>();
    EXPECT_GE(id, 1);
    EXPECT_TRUE(ids.insert(id).second) << "id " << id << " twice";
    const std::string cls = o["class"];
    EXPECT_GE(ObjectClassIndex(cls), 0) << cls;
    double sum = 0.0;
    for (const std::string_view name : kObjectClassNames) {
      sum += o["class_probabilities"][std::string(name)].get<double>();
    }
    EXPECT_NEAR(sum, 1.0, 1e-3) << o.dump();
    EXPECT_NEAR(o["confidence"].get<double>(), o["class_probabilities"][cls].get<double>(), 1e-6);
    EXPECT_GE(o["views"].get<int>(), 2) << o.dump();
    EXPECT_FALSE(o["robots"].empty()) << o.dump();
    EXPECT_GT(o["height_m"].get<double>(), 0.0) << o.dump();
    EXPECT_LE(o["first_seen"].get<double>(), o["last_seen"].get<double>()) << o.dump();
    EXPECT_EQ(o["position"], o["footprint"]["centre"]);
    if (!o["crop"].is_null()) {
      EXPECT_NE(listing.find(o["crop"].get<std::string>()), std::string::npos) << o.dump();
    }
    ASSERT_TRUE(o["confirmed"].is_boolean()) << o.dump();
    EXPECT_GE(o["baseline_m"].get<double>(), 0.0) << o.dump();
    if (o["confirmed"].get<bool>()) {
      EXPECT_GE(o["baseline_m"].get<double>(), 0.5) << o.dump();
      EXPECT_GE(o["confidence"].get<double>(), 0.6) << o.dump();
    }
  }

  // Against the world.
  Result<sim::Scenario> loaded = sim_dds::LoadScenarioFile(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  Result<sim_dds::LoadedScenario> world = sim_dds::LoadScenarioWorld(*loaded);
  ASSERT_TRUE(world.ok()) << world.status().ToString();
  ASSERT_NE(world->world3d, nullptr);
  const sim::World3D& w = *world->world3d;
  const std::vector<sim::WorldObject>& truth = w.objects();
  ASSERT_GE(truth.size(), 6u);
  // Which objects came within the camera's view from two places, and the
  // confirmed objects against the world (tests/scoring/objects_scoring.h).
  Result<std::vector<std::vector<Eigen::Vector2d>>> viewpoints =
      scoring::ObjectViewpoints(w, out + "/trajectories", 3);
  ASSERT_TRUE(viewpoints.ok()) << viewpoints.status().ToString();
  const scoring::ObjectScore score = scoring::ScoreObjects(doc, truth, *viewpoints);
  std::printf(
      "objects.json: %d confirmed objects, %d tentative (%d detections): precision %.3f (%d "
      "real, %d twice, %d spurious), recall %.3f (%d of %d in view), class %.3f, position error "
      "%.3f m; world %zu objects; wall %.1f s\n",
      score.confirmed(), score.tentative, doc["stats"]["detections"].get<int>(), score.precision(),
      score.real, score.twice, score.spurious, score.recall(), score.found, score.in_view,
      score.class_share(), score.position_error(), truth.size(), wall_s);
  ASSERT_GE(score.in_view, 3) << "60 s of mission should bring objects into view";
  EXPECT_EQ(score.twice, 0) << "an object counted twice";
  EXPECT_GE(score.precision(), 0.7);
  EXPECT_GE(score.recall(), 0.6);
  EXPECT_GE(score.class_share(), 0.7);
  EXPECT_LE(score.position_error(), 0.2);
  ExpectNoOrphans(run.summary);
}

}  // namespace
}  // namespace cartomatic
