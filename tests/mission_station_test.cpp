// Mission cases with the ground station (issues 7, 15, 18): the station
// records and serves the mission, survives a restart, a late start and a
// crash with every keyframe, and writes walls and a topology that match the
// generated building. One executable with tests/mission_test.cpp
// (mission_fixture.h).
#include <gmock/gmock.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "robot/sim/building_generator.h"  // Issue 15: the world's rooms.
#include "shared/core/wall_types.h"
#include "tests/mission_fixture.h"

namespace cartomatic {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace mission_test;  // NOLINT(build/namespaces): the cases' shared vocabulary.

// Issue 15 §2–4: a 3-robot mission with the station writes walls.geojson
// that validates (structure, the frame member, finite segments, types from the
// vocabulary) and whose walls lie on the building's true walls: the length
// within 0.1 m of an edge between a free and a wall cell of the generated
// plan (the scenario's building, rebuilt here). Budget: 40 s of simulated time.
TEST(MissionTest, StationWritesWallsOnTheTrueWalls) {
  const std::string out = OutDir("walls");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run =
      RunMission({"--scenario", scenario, "--abort-after", "40"}, out, Domain(75));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const std::string bundle = run.summary["gcs"]["bundle"];
  const json g = json::parse(Shell("unzip -p " + bundle + " '*/walls.geojson'"), nullptr, false);
  ASSERT_TRUE(g.is_object()) << "walls.geojson missing from " << bundle;
  EXPECT_EQ(g["type"], "FeatureCollection");
  EXPECT_EQ(g["frame"], "cartomatic mission frame, metres (not WGS 84)");
  ASSERT_TRUE(g["features"].is_array());
  sim::BuildingOptions bo;
  bo.rooms = 6;
  bo.length = 18.0;
  bo.resolution = 0.05;
  bo.seed = 3;
  bo.wall_cells = 3;
  const sim::Building building = sim::GenerateBuilding(bo);
  const Grid2D<uint8_t>& plan = building.occupancy;
  // Within 0.1 m of both a wall cell and a free cell: on a wall face.
  const auto on_face = [&](const Eigen::Vector2d& p) {
    bool wall = false, free = false;
    for (double dx = -0.1; dx <= 0.1001; dx += 0.05) {
      for (double dy = -0.1; dy <= 0.1001; dy += 0.05) {
        const CellIndex c = plan.limits().WorldToCell(p + Eigen::Vector2d(dx, dy));
        const uint8_t v = plan.ValueOr(c, 255);
        wall |= v == 100;
        free |= v == 0;
      }
    }
    return wall && free;
  };
  double total = 0.0, on = 0.0;
  for (const json& f : g["features"]) {
    ASSERT_EQ(f["geometry"]["type"], "LineString");
    const json& c = f["geometry"]["coordinates"];
    ASSERT_EQ(c.size(), 2u);
    const Eigen::Vector2d a(c[0][0].get<double>(), c[0][1].get<double>());
    const Eigen::Vector2d b(c[1][0].get<double>(), c[1][1].get<double>());
    ASSERT_TRUE(a.allFinite() && b.allFinite()) << f.dump();
    const json& p = f["properties"];
    EXPECT_TRUE(IsWallType(p["type"].get<std::string>())) << f.dump();
    const double conf = p["confidence"].get<double>();
    EXPECT_TRUE(conf >= 0.0 && conf <= 1.0) << f.dump();
    EXPECT_TRUE(std::isfinite(p["offset_sigma_m"].get<double>()) &&
                std::isfinite(p["angle_sigma_rad"].get<double>()))
        << f.dump();
    const int n = std::max(1, static_cast<int>((b - a).norm() / 0.05));
    for (int k = 0; k < n; ++k) {
      const double piece = (b - a).norm() / n;
      total += piece;
      if (on_face(a + (k + 0.5) / n * (b - a))) on += piece;
    }
  }
  std::printf("walls.geojson: %zu walls, %.1f m, %.3f on true walls\n", g["features"].size(), total,
              total > 0 ? on / total : 0.0);
  EXPECT_GT(total, 20.0) << "40 s of three robots exploring";
  // Measured 2026-12-21, 4 runs: 0.944-0.992 of 53-68 m on true walls.
  EXPECT_GE(on, 0.9 * total);
  ExpectNoOrphans(run.summary);
}

// With the ground station (no --headless): the runner starts the mission
// through gcs-server's REST API, follows the MissionCommand it publishes, and
// at the end downloads the station's archive; the station's SQLite file holds
// the mission, its map and the commands with who gave them.
TEST(MissionTest, GroundStationStartsRecordsAndServesTheMission) {
  const std::string out = OutDir("gcs");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run =
      RunMission({"--scenario", scenario, "--abort-after", "40"}, out, Domain(66));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  EXPECT_EQ(run.summary["outcome"], "aborted") << run.log;
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const std::string bundle = run.summary["gcs"]["bundle"];
  EXPECT_TRUE(fs::exists(out + "/gcs/missions.db"));
  EXPECT_TRUE(fs::exists(out + "/gcs/token"));
  EXPECT_EQ(
      fs::status(out + "/gcs/token").permissions() & (fs::perms::group_all | fs::perms::others_all),
      fs::perms::none);
  // The archive holds the map, its YAML and the event log (checked by Info-ZIP).
  const std::string list = Shell("unzip -l " + bundle);
  for (const char* f : {"map.pgm", "map.yaml", "map.png", "trajectories.json", "events.json",
                        "coverage.json", "mission.json"}) {
    EXPECT_NE(list.find(f), std::string::npos) << f << " not in " << bundle << ":\n" << list;
  }
  const std::string pgm = Shell("unzip -p " + bundle + " '*/map.pgm' | head -c 2");
  EXPECT_EQ(pgm, "P5");
  const json events = json::parse(Shell("unzip -p " + bundle + " '*/events.json'"), nullptr, false);
  ASSERT_TRUE(events.is_object());
  int starts = 0, aborts = 0;
  for (const json& e : events["events"]) {
    if (e["kind"] != "command") continue;
    EXPECT_EQ(e["who"], "bearer");
    const std::string m = e["message"];
    starts += m.rfind("start", 0) == 0 ? 1 : 0;
    aborts += m.rfind("abort", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(starts, 1);
  EXPECT_EQ(aborts, 1);
  const json mission =
      json::parse(Shell("unzip -p " + bundle + " '*/mission.json'"), nullptr, false);
  EXPECT_EQ(mission["state"], "aborted");
  EXPECT_GT(mission["explored_m2"].get<double>(), 20.0);  // 40 s of three robots exploring.
  ExpectEveryKeyframeStored(run, out);
  ExpectNoOrphans(run.summary);
}

// The station is SIGKILLed 12 s into the mission and comes back 8 s later: it
// resumes the mission from its store and asks the robots for what it missed
// meanwhile; they re-send it from their journals.
TEST(MissionTest, RestartedStationEndsWithEveryKeyframe) {
  const std::string out = OutDir("gcs_restart");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run = RunMission(
      {"--scenario", scenario, "--abort-after", "40", "--station-outage", "12:8"}, out, Domain(68));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  EXPECT_EQ(run.summary["gcs"]["restarts"], 1) << run.log;
  ExpectEveryKeyframeStored(run, out);
  ExpectNoOrphans(run.summary);
}

// The station starts 10 s into the mission (`--station-late 10`): the runner
// started the mission over DDS, the station adopts it from the fleet's
// durable MissionCommand history, asks every robot for what it recorded
// before, and aborts the mission itself at 100 s (the runner's --abort-after
// goes through it). Its final map holds every keyframe and is as large as
// the robots' merged map. The catch-up is paced on wall time (20 keyframes
// per robot every 2 s) and took 3.6–5.1 s of wall time (docs/benchmarks.md);
// on an idle machine the lockstep runs at ~12x, so the 45 simulated seconds
// this test once gave it were ~3.8 s of wall time and it failed (int12):
// now 90 simulated seconds (~8 s wall at 12x; it took 42.5-60.2 s, 4.0-5.1 s
// wall, in int12's runs) for a third less backlog.
TEST(MissionTest, LateStationAdoptsTheMissionWithEveryKeyframe) {
  const std::string out = OutDir("gcs_late");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run = RunMission(
      {"--scenario", scenario, "--abort-after", "100", "--station-late", "10"}, out, Domain(71));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  EXPECT_EQ(run.summary["outcome"], "aborted") << run.log;
  const json& late = run.summary["gcs"]["late"];
  ASSERT_TRUE(late.is_object()) << run.summary["gcs"].dump(2);
  EXPECT_GE(late["started_s"].get<double>(), 10.0);
  EXPECT_TRUE(late["adopted"].get<bool>()) << late.dump();
  EXPECT_GE(late["adopted_t"].get<double>(), 10.0) << late.dump();
  // Caught up before the end (an outcome); how long it took is a timing figure
  // (the station's start-up is wall time while the simulation runs on), printed
  // and recorded in docs/benchmarks.md, not asserted.
  ASSERT_FALSE(late["caught_up_s"].is_null()) << late.dump() << "\n" << run.log;
  std::printf("late station: caught up %.2f s simulated (%.2f s wall) after it came up at %.2f s\n",
              late["caught_up_s"].get<double>(), late["caught_up_wall_s"].get<double>(),
              late["started_s"].get<double>());
  ExpectEveryKeyframeStored(run, out);

  // The adopted mission, its abort from the station, in its archive.
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const std::string bundle = run.summary["gcs"]["bundle"];
  const json mission =
      json::parse(Shell("unzip -p " + bundle + " '*/mission.json'"), nullptr, false);
  EXPECT_EQ(mission["id"], run.summary["gcs"]["mission_id"]);
  EXPECT_EQ(mission["state"], "aborted");
  EXPECT_FALSE(mission["adopted_t"].is_null()) << mission.dump();
  const json events = json::parse(Shell("unzip -p " + bundle + " '*/events.json'"), nullptr, false);
  ASSERT_TRUE(events.is_object());
  int adopted = 0, aborts = 0;
  for (const json& e : events["events"]) {
    const std::string m = e["message"];
    adopted += m.find("adopted") != std::string::npos ? 1 : 0;
    aborts += e["kind"] == "command" && m.rfind("abort", 0) == 0 && e["who"] == "bearer" ? 1 : 0;
  }
  EXPECT_EQ(adopted, 1) << events.dump(2);
  EXPECT_EQ(aborts, 1) << events.dump(2);
  ExpectNoOrphans(run.summary);
}

// Issue 15 §3–4: a 3-robot mission with the station writes topology.json
// (in the bundle) that validates — every area positive, every door joining
// two different spaces, the graph connected — and matches the world's rooms:
// the spaces lie in the building's rooms and corridor, rooms are found in
// distinct true rooms, and the doors sit on true doors. The building is the
// scenario's (WriteScenario), regenerated here; the mission frame is the
// simulator's world frame.
TEST(MissionTest, ThreeRobotsWriteATopology) {
  const std::string out = OutDir("topology");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run = RunMission({"--scenario", scenario, "--abort-after", "90"}, out,
                                    Domain(76), std::chrono::seconds(300));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const std::string bundle = run.summary["gcs"]["bundle"];
  const std::string text = Shell("unzip -p " + bundle + " '*/topology.json'");
  const json t = json::parse(text, nullptr, false);
  ASSERT_TRUE(t.is_object()) << "topology.json missing or not JSON in " << bundle;
  EXPECT_EQ(t["frame"], "cartomatic mission frame, metres");
  const size_t n = t["spaces"].size();
  ASSERT_GE(n, 2u) << text;
  std::vector<size_t> parent(n);
  for (size_t k = 0; k < n; ++k) parent[k] = k;
  const auto find = [&](size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const json& s : t["spaces"]) EXPECT_GT(s["area_m2"].get<double>(), 0.0) << s.dump();
  for (const json& d : t["doors"]) {
    const int a = d["spaces"][0], b = d["spaces"][1];
    ASSERT_TRUE(a >= 0 && b >= 0 && a != b && a < int(n) && b < int(n)) << d.dump();
    parent[find(a)] = find(b);
  }
  for (size_t k = 1; k < n; ++k) EXPECT_EQ(find(k), find(0)) << "space " << k << " unreachable";

  sim::BuildingOptions o;
  o.rooms = 6;
  o.length = 18.0;
  o.resolution = 0.05;
  o.seed = 3;
  o.wall_cells = 3;
  const sim::Building building = sim::GenerateBuilding(o);
  std::vector<Eigen::AlignedBox2d> truth = building.rooms;
  truth.push_back(building.corridor);
  double area = 0.0, area_inside = 0.0;
  std::set<size_t> rooms_found;
  for (const json& s : t["spaces"]) {
    const Eigen::Vector2d c(s["centroid"][0].get<double>(), s["centroid"][1].get<double>());
    const double a = s["area_m2"].get<double>();
    area += a;
    for (size_t k = 0; k < truth.size(); ++k) {
      if (!truth[k].contains(c)) continue;
      area_inside += a;
      if (k < building.rooms.size() && s["kind"] == "room") rooms_found.insert(k);
    }
  }
  EXPECT_GE(area_inside, 0.9 * area) << text;
  int doors_on_truth = 0;
  for (const json& d : t["doors"]) {
    const Eigen::Vector2d p(d["position"][0].get<double>(), d["position"][1].get<double>());
    for (const Eigen::AlignedBox2d& door : building.doors) {
      if ((door.center() - p).norm() <= 0.3) ++doors_on_truth;
    }
  }
  std::printf("topology.json: %zu spaces (%zu true rooms found), %zu doors (%d on true doors)\n", n,
              rooms_found.size(), t["doors"].size(), doors_on_truth);
  EXPECT_GE(rooms_found.size(), 3u) << text;  // 90 s of three robots: at least half the rooms.
  EXPECT_GE(doors_on_truth, int(0.8 * t["doors"].size())) << text;
  EXPECT_GE(t["doors"].size(), rooms_found.size()) << "a room found without its door";
  ExpectNoOrphans(run.summary);
}

// Issue 18 §3, the runner supervises: the station is SIGKILLed 20 s into
// the mission as a crash (not the --station-outage test hook, which restarts
// it itself); the runner starts it again on the same data folder, the new
// station resumes the mission from SQLite and asks the robots for what it
// missed, and the mission runs to its end with the station serving it.
// Before: `gcs_crashed`, exit 1, 40 % coverage.
TEST(MissionTest, CrashedStationIsRestartedAndTheMissionGoesOn) {
  const std::string out = OutDir("gcs_crash");
  const std::string scenario = WriteScenario(out, 200.0);
  const MissionRun run =
      RunMission({"--scenario", scenario, "--kill-station-at", "20"}, out, Domain(80));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  EXPECT_NE(run.summary["outcome"], "gcs_crashed") << run.log;
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  EXPECT_EQ(run.summary["gcs"]["crashes"], 1) << run.log;
  EXPECT_EQ(run.summary["gcs"]["restarts"], 1) << run.log;
  std::printf("outcome %s, coverage %.3f\n", run.summary["outcome"].dump().c_str(),
              run.summary["coverage"].get<double>());
  // Measured 75.5 % and 99.4 % in two runs, 92.7 % for the same scenario
  // without the crash (docs/benchmarks.md); before the supervision:
  // gcs_crashed, exit 1, 40 %.
  EXPECT_GE(run.summary["coverage"].get<double>(), 0.70) << run.summary.dump(2);
  // The restarted station served the mission: its bundle, with the mission
  // ended (not "running" forever) and every keyframe in its final map.
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const json mission = json::parse(
      Shell("unzip -p " + run.summary["gcs"]["bundle"].get<std::string>() + " '*/mission.json'"),
      nullptr, false);
  ASSERT_TRUE(mission.is_object());
  EXPECT_NE(mission["state"], "running");
  ExpectEveryKeyframeStored(run, out);
  ExpectNoOrphans(run.summary);
}

}  // namespace
}  // namespace cartomatic
