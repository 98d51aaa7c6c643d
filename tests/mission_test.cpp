// Multi-process tests of `cartomatic mission` (issue 5 §5): the built
// cartomatic, cartomatic-sim and minirex-node (found next to this test) run a
// whole mission in lockstep on a generated 6-room building with 3 robots, so
// the simulated outcome does not depend on the machine's speed. Each test runs
// on its own DDS domain (CARTOMATIC_TEST_DOMAIN, set per CTest case, 60..99; the DDS unit tests use
// 110..121).
#include <gmock/gmock.h>
#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "robot/evaluation/surface_accuracy.h"
#include "robot/sim/building_generator.h"  // Issue 15: the world's rooms.
#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/objects.h"  // Issue 16: the class vocabulary.
#include "shared/core/rgbd.h"
#include "shared/core/wall_types.h"
#include "shared/dds/conversions.h"  // Issue 19 (interop2): the goal over DDS.
#include "shared/dds/endpoints.h"
#include "shared/dds/participant.h"
#include "shared/io/file_util.h"
#include "shared/io/ply_writer.h"
#include "shared/process/process_group.h"
#include "tests/scoring/objects_scoring.h"

namespace cartomatic {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string BinDir() { return fs::read_symlink("/proc/self/exe").parent_path().string(); }

int Domain(int fallback) {
  const char* env = std::getenv("CARTOMATIC_TEST_DOMAIN");
  return env && *env ? std::atoi(env) : fallback;
}

// A fresh output folder under the test's working directory.
std::string OutDir(const std::string& name) {
  const fs::path dir = fs::current_path() / "mission_test_out" / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir.string();
}

// The test scenario: a generated building of 6 rooms along an 18 m corridor,
// 3 robots, lockstep, a budget of simulated time.
std::string WriteScenario(const std::string& dir, double time_limit_s) {
  fs::create_directories(dir);
  const json scenario = {
      {"building",
       {{"rooms", 6}, {"length", 18.0}, {"resolution", 0.05}, {"seed", 3}, {"wall_cells", 3}}},
      {"robots", 3},
      {"speed", 0.0},
      {"seed", 1},
      {"time_limit_s", time_limit_s},
      {"strategy", "minpos"}};
  const std::string path = dir + "/../" + fs::path(dir).filename().string() + "_scenario.json";
  EXPECT_TRUE(io::WriteFileAtomically(path, scenario.dump(2)).ok());
  return path;
}

// Stdout of a shell command (the archive is checked with Info-ZIP's unzip).
std::string Shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  pclose(pipe);
  return out;
}

struct MissionRun {
  std::optional<process::ChildExit> exit;
  std::string log;
  json summary;
};

// Runs `cartomatic mission ARGS --out out --domain D`, waiting up to
// timeout (wall). `during` (optional) is called with the group while it runs.
MissionRun RunMission(
    std::vector<std::string> args, const std::string& out, int domain,
    std::chrono::seconds timeout = std::chrono::seconds(540),
    const std::function<void(process::ProcessGroup&, const std::string&)>& during = {}) {
  std::vector<std::string> argv = {BinDir() + "/cartomatic", "mission"};
  argv.insert(argv.end(), args.begin(), args.end());
  for (const std::string& a :
       {std::string("--out"), out, std::string("--domain"), std::to_string(domain),
        std::string("--lockstep-timeout"), std::string("30")}) {
    argv.push_back(a);
  }
  fs::create_directories(fs::path(out).parent_path());
  const std::string log = out + ".log";
  process::ProcessGroup group;
  MissionRun run;
  Result<pid_t> pid = group.Spawn({.name = "mission", .argv = argv, .log_path = log});
  EXPECT_TRUE(pid.ok()) << pid.status().ToString();
  if (!pid.ok()) return run;
  if (during) during(group, log);
  run.exit = group.WaitAny(timeout);
  if (!run.exit) {
    ADD_FAILURE() << "cartomatic mission did not end within " << timeout.count() << " s";
    group.StopAll(std::chrono::seconds(20));
  }
  Result<std::string> text = io::ReadFileToString(log);
  run.log = text.ok() ? *text : "";
  Result<std::string> summary = io::ReadFileToString(out + "/summary.json");
  if (summary.ok()) run.summary = json::parse(*summary, nullptr, false);
  return run;
}

// No process of the mission outlives it.
void ExpectNoOrphans(const json& summary) {
  ASSERT_TRUE(summary.contains("processes"));
  for (const json& p : summary["processes"]) {
    const int pid = p["pid"].get<int>();
    EXPECT_TRUE(p.contains("description")) << p.dump() << " has no recorded exit";
    EXPECT_NE(kill(pid, 0), 0) << p["name"] << " (pid " << pid << ") is still running";
  }
}

void ExpectOutputs(const std::string& out, int robots) {
  for (const char* f : {"scenario.json", "merged_map.pgm", "merged_map.yaml", "merged_map.png",
                        "coverage.csv", "coverage.png", "summary.json", "logs/sim.log"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  for (int r = 0; r < robots; ++r) {
    const std::string name = "robot_" + std::to_string(r);
    EXPECT_TRUE(fs::exists(out + "/trajectories/" + name + "_estimated.txt")) << name;
    EXPECT_TRUE(fs::exists(out + "/trajectories/" + name + "_truth.txt")) << name;
    EXPECT_TRUE(fs::exists(out + "/logs/" + name + ".log")) << name;
  }
}

TEST(MissionTest, ThreeRobotsCoverTheBuilding) {
  const std::string out = OutDir("cover");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run = RunMission({"--scenario", scenario, "--headless"}, out, Domain(60));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  EXPECT_GE(run.summary["coverage"].get<double>(), 0.95) << run.summary.dump(2);
  EXPECT_FALSE(run.summary["time_to_90_s"].is_null());
  ASSERT_EQ(run.summary["robots"].size(), 3u);
  for (const json& r : run.summary["robots"]) {
    EXPECT_FALSE(r["lost"].get<bool>()) << r.dump();
    EXPECT_GT(r["distance_m"].get<double>(), 1.0) << r.dump();
    EXPECT_GT(r["dds"]["fleet_bytes_per_sim_s"].get<double>(), 0.0) << r.dump();
    const double rmse = r["trajectory_rmse_m"].get<double>();
    std::printf("robot %d: trajectory RMSE %.3f m\n", r["robot"].get<int>(), rmse);
    // Every robot keeps track. Before wheel odometry and the weak-axis hold
    // (robot/slam/weak_direction.h), one robot in about half of these runs
    // ran away along the corridor (RMSE 0.6-9 m); in-process, 18 seeds of
    // this building now stay under 0.16 m (fleet_slam_bench).
    EXPECT_LT(rmse, 0.3) << r.dump();
  }
  EXPECT_GT(run.summary["map_accuracy"]["precision"].get<double>(), 0.8);
  EXPECT_EQ(run.summary["missing_robot_files"].size(), 0u) << run.summary.dump(2);
  ExpectOutputs(out, 3);
  ExpectNoOrphans(run.summary);
}

TEST(MissionTest, AbortStopsEveryRobotWithinASecond) {
  const std::string out = OutDir("abort");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run =
      RunMission({"--scenario", scenario, "--headless", "--abort-after", "25"}, out, Domain(61));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  EXPECT_EQ(run.summary["outcome"], "aborted");
  for (const json& r : run.summary["robots"]) {
    EXPECT_EQ(r["final_state"], "aborted") << r.dump();
    ASSERT_TRUE(r.contains("abort")) << r.dump();
    ASSERT_FALSE(r["abort"]["aborted_after_s"].is_null()) << r.dump();
    EXPECT_LE(r["abort"]["aborted_after_s"].get<double>(), 1.0) << r.dump();
    // Ground truth: still after 1 s of simulated time.
    EXPECT_LE(r["abort"]["moved_after_1s_m"].get<double>(), 0.02) << r.dump();
  }
  ExpectNoOrphans(run.summary);
}

TEST(MissionTest, InterruptAbortsStopsEverythingAndWritesTheOutputs) {
  const std::string out = OutDir("interrupt");
  const std::string scenario = WriteScenario(out, 900.0);
  auto interrupt_once_started = [](process::ProcessGroup& group, const std::string& log) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
    while (std::chrono::steady_clock::now() < deadline) {
      Result<std::string> text = io::ReadFileToString(log);
      if (text.ok() && text->find("mission:     20 s") != std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    EXPECT_TRUE(group.Kill("mission", SIGINT).ok());
  };
  const MissionRun run =
      RunMission({"--scenario", scenario, "--headless", "--progress-period", "10"}, out, Domain(62),
                 std::chrono::seconds(540), interrupt_once_started);
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_EQ(run.exit->kind, process::ChildExit::Kind::kExited) << run.exit->ToString();
  EXPECT_EQ(run.exit->exit_code, 128 + SIGINT) << run.log;
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  EXPECT_EQ(run.summary["outcome"], "interrupted");
  for (const json& r : run.summary["robots"]) EXPECT_EQ(r["final_state"], "aborted") << r.dump();
  ExpectOutputs(out, 3);
  ExpectNoOrphans(run.summary);
}

TEST(MissionTest, KilledRobotIsRecordedAndTheOthersFinishTheMap) {
  const std::string out = OutDir("kill");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run = RunMission(
      {"--scenario", scenario, "--headless", "--kill-robot-after", "1:30"}, out, Domain(63));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  EXPECT_GE(run.summary["coverage"].get<double>(), 0.95) << run.summary.dump(2);
  const json& killed = run.summary["robots"][1];
  EXPECT_TRUE(killed["lost"].get<bool>()) << killed.dump();
  EXPECT_THAT(killed["lost_reason"].get<std::string>(), testing::HasSubstr("SIGKILL"));
  bool recorded = false;
  for (const json& p : run.summary["processes"]) {
    if (p["name"] == "robot_1") {
      recorded = true;
      EXPECT_EQ(p["signal"], "SIGKILL") << p.dump();
      EXPECT_TRUE(p["during_mission"].get<bool>()) << p.dump();
      EXPECT_TRUE(p["killed_by_test"].get<bool>()) << p.dump();
    } else {
      EXPECT_TRUE(p["clean"].get<bool>()) << p.dump();
    }
  }
  EXPECT_TRUE(recorded);
  ExpectNoOrphans(run.summary);
}

TEST(MissionTest, BadScenarioFailsWithAClearMessage) {
  const std::string out = OutDir("bad");
  const std::string path = out + "_scenario.json";
  ASSERT_TRUE(io::WriteFileAtomically(path, R"({"building": {"rooms": 4}, "robots": 40})").ok());
  const MissionRun run =
      RunMission({"--scenario", path, "--headless"}, out, Domain(64), std::chrono::seconds(60));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_EQ(run.exit->kind, process::ChildExit::Kind::kExited);
  EXPECT_NE(run.exit->exit_code, 0);
  EXPECT_THAT(run.log, testing::HasSubstr("robots must be 1..32, got 40"));

  const MissionRun missing_map = RunMission({"--map", out + "/no_such_map.yaml", "--headless"}, out,
                                            Domain(64), std::chrono::seconds(60));
  ASSERT_TRUE(missing_map.exit.has_value());
  EXPECT_NE(missing_map.exit->exit_code, 0);
  EXPECT_THAT(missing_map.log, testing::HasSubstr("no_such_map.yaml"));
}

// Issue 13, the open start area: the 6-room building inside a 40 m yard and
// its perimeter wall (building.yard); 3 robots start in the middle of the
// yard, 20 m from every wall (beyond the matcher's 15 m). Before the far
// returns were matched in the open (slam.open_space_points) all four robots
// of such a run were 0.2-7 m off within 20 s and the merged map's precision
// was 0.15. The test asks for honesty, and that most robots keep track: every
// robot either stays localised (RMSE near what was measured, 0.04-0.11 m) or
// the summary reports it lost; the map is good or the summary says it is not.
// Budget: 120 simulated seconds.
TEST(MissionTest, OpenStartAreaStaysLocalisedOrReportsTheLoss) {
  const std::string out = OutDir("open_space");
  fs::create_directories(out);
  const json scenario = {{"building",
                          {{"rooms", 6},
                           {"length", 18.0},
                           {"resolution", 0.05},
                           {"seed", 3},
                           {"wall_cells", 3},
                           {"yard", 40.0}}},
                         {"robots", 3},
                         {"speed", 0.0},
                         {"seed", 1},
                         {"time_limit_s", 120.0},
                         {"strategy", "minpos"}};
  const std::string path = out + "_scenario.json";
  ASSERT_TRUE(io::WriteFileAtomically(path, scenario.dump(2)).ok());
  const MissionRun run = RunMission({"--scenario", path, "--headless"}, out, Domain(70));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  ASSERT_EQ(run.summary["robots"].size(), 3u);
  int localised = 0;
  std::vector<int> reported_lost;
  for (const json& r : run.summary["robots"]) {
    const double rmse = r["trajectory_rmse_m"].get<double>();
    const json& loc = r["localisation"];
    std::printf("robot %d: RMSE %.3f m, %s, %.0f s degraded, worst quality %.2f, %d losses\n",
                r["robot"].get<int>(), rmse, loc["state"].get<std::string>().c_str(),
                loc["time_degraded_s"].get<double>(), loc["worst_quality"].get<double>(),
                loc["losses"].get<int>());
    const bool lost = loc["state"] == "lost";
    if (lost) reported_lost.push_back(r["robot"].get<int>());
    if (!lost && loc["losses"].get<int>() == 0) {
      // Never lost: then it must really have kept track.
      EXPECT_LT(rmse, 0.3) << r.dump(2);
      ++localised;
    } else {
      // Lost: the summary says so, with the time and its worst quality.
      EXPECT_GT(loc["losses"].get<int>(), 0) << r.dump(2);
      EXPECT_FALSE(loc["first_lost_at_s"].is_null()) << r.dump(2);
    }
  }
  EXPECT_GE(localised, 2) << run.summary.dump(2);
  const double precision = run.summary["map_accuracy"]["precision"].get<double>();
  std::printf("merged map precision %.3f, coverage %.3f (all robots %.3f): %s\n", precision,
              run.summary["coverage"].get<double>(),
              run.summary["coverage_all_robots"].get<double>(),
              run.summary["localisation_verdict"].get<std::string>().c_str());
  // Never a wrong map presented as a good one: either it is good, or the
  // summary and the mission's last words say which robots are lost.
  if (reported_lost.empty()) {
    EXPECT_TRUE(run.summary["localisation_ok"].get<bool>());
    EXPECT_GE(precision, 0.9) << run.summary.dump(2);
    EXPECT_EQ(run.summary["coverage"], run.summary["coverage_all_robots"]);
  } else {
    EXPECT_FALSE(run.summary["localisation_ok"].get<bool>());
    EXPECT_THAT(run.summary["localisation_verdict"].get<std::string>(),
                testing::HasSubstr("lost and not relocalised"));
    EXPECT_LE(run.summary["coverage"].get<double>(),
              run.summary["coverage_all_robots"].get<double>());
    EXPECT_THAT(run.log, testing::HasSubstr("LOST, not relocalised"));
  }
  ExpectNoOrphans(run.summary);
}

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

}  // namespace
// Known cells (m²) of the station's final map in its bundle: the map.pgm
// pixels that are not 205 (unknown), at map.yaml's resolution.
double BundleMapArea(const std::string& bundle) {
  const std::string pgm = Shell("unzip -p " + bundle + " '*/map.pgm'");
  const std::string yaml = Shell("unzip -p " + bundle + " '*/map.yaml'");
  // The header: "P5", width, height, maxval, with '#' comments between them.
  std::vector<std::string> header;
  size_t at = 0;
  while (header.size() < 4 && at < pgm.size()) {
    if (std::isspace(static_cast<unsigned char>(pgm[at]))) {
      ++at;
    } else if (pgm[at] == '#') {
      at = pgm.find('\n', at);
      if (at == std::string::npos) break;
    } else {
      const size_t token_end = pgm.find_first_of(" \t\r\n", at);
      header.push_back(pgm.substr(at, token_end - at));
      at = token_end;
    }
  }
  const size_t width = header.size() == 4 ? std::stoul(header[1]) : 0;
  const size_t height = header.size() == 4 ? std::stoul(header[2]) : 0;
  const size_t data = at + 1;  // One whitespace after maxval.
  if (header.size() != 4 || header[0] != "P5" || width == 0 || pgm.size() < data + width * height) {
    ADD_FAILURE() << "map.pgm of " << bundle << " does not parse";
    return 0.0;
  }
  const size_t resolution_at = yaml.find("resolution:");
  if (resolution_at == std::string::npos) {
    ADD_FAILURE() << "map.yaml of " << bundle << " has no resolution";
    return 0.0;
  }
  const double resolution = std::atof(yaml.c_str() + resolution_at + 11);
  size_t known = 0;
  for (size_t i = data; i < data + width * height; ++i) {
    known += static_cast<uint8_t>(pgm[i]) != 205 ? 1 : 0;
  }
  return static_cast<double>(known) * resolution * resolution;
}

// Every keyframe each robot recorded is in the station's store and final map:
// recorded (the robot's own count, its stats.json) == stored for every robot,
// the count each robot announced with its final mode among them, and the
// bundle downloaded once the station's final map held them all.
void ExpectEveryKeyframeStored(const MissionRun& run, const std::string& out) {
  ASSERT_TRUE(run.summary["gcs"].contains("keyframes")) << run.log;
  const json& k = run.summary["gcs"]["keyframes"];
  EXPECT_TRUE(k["complete"].get<bool>()) << k.dump(2) << "\n" << run.log;
  EXPECT_TRUE(k["final_map"].get<bool>()) << k.dump(2) << "\n" << run.log;
  ASSERT_EQ(k["robots"].size(), 3u) << k.dump(2);
  uint64_t stored = 0;
  for (const json& r : k["robots"]) {
    const int robot = r["robot"];
    EXPECT_GT(r["recorded"].get<int>(), 5) << r.dump();
    EXPECT_EQ(r["stored"], r["recorded"]) << r.dump();
    EXPECT_EQ(r["missing"], 0) << r.dump();
    EXPECT_EQ(r["final"], r["recorded"]) << r.dump();  // Announced in its final mode.
    const json stats = json::parse(
        Shell("cat " + out + "/robot_" + std::to_string(robot) + "/stats.json"), nullptr, false);
    ASSERT_TRUE(stats.is_object()) << robot;
    EXPECT_EQ(stats["keyframes_recorded"], r["recorded"]) << robot;
    EXPECT_EQ(stats["journal"]["stored"], r["recorded"]) << robot;
    stored += r["stored"].get<uint64_t>();
  }
  EXPECT_EQ(k["in_map"].get<uint64_t>(), stored);
  // The final map the operator downloads is as large as what the robots
  // mapped in this very run (their merged tiles' coverage of the reachable
  // area): measured 1.00–1.02 over nine runs of the three cases
  // (docs/benchmarks.md); without the keyframes of a station's absence it
  // would be a third smaller.
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const double area = BundleMapArea(run.summary["gcs"]["bundle"]);
  const double fleet =
      run.summary["coverage"].get<double>() * run.summary["reachable_area_m2"].get<double>();
  std::printf("station's final map %.1f m2, the robots' merged map %.1f m2 (ratio %.3f)\n", area,
              fleet, fleet > 0 ? area / fleet : 0.0);
  EXPECT_GT(area, 0.95 * fleet) << k.dump(2);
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

// The station starts 15 s into the mission (`--station-late 15`): the runner
// started the mission over DDS, the station adopts it from the fleet's
// durable MissionCommand history, asks every robot for what it recorded
// before, and aborts the mission itself at 60 s (the runner's --abort-after
// goes through it). Its final map holds every keyframe and is as large as
// the robots' merged map. 45 simulated seconds to catch up (about 9 s of
// wall time here): the catch-up is paced on wall time (20 keyframes per
// robot every 2 s) and took 3.6–4.1 s of wall time (docs/benchmarks.md).
TEST(MissionTest, LateStationAdoptsTheMissionWithEveryKeyframe) {
  const std::string out = OutDir("gcs_late");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run = RunMission(
      {"--scenario", scenario, "--abort-after", "60", "--station-late", "15"}, out, Domain(71));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  EXPECT_EQ(run.summary["outcome"], "aborted") << run.log;
  const json& late = run.summary["gcs"]["late"];
  ASSERT_TRUE(late.is_object()) << run.summary["gcs"].dump(2);
  EXPECT_GE(late["started_s"].get<double>(), 15.0);
  EXPECT_TRUE(late["adopted"].get<bool>()) << late.dump();
  EXPECT_GE(late["adopted_t"].get<double>(), 15.0) << late.dump();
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

// Issue 18 §6: the whole bus loses 10 % of every process's outgoing packets
// (Cyclone's XmitLossiness, cartomatic mission --dds-loss), domain 82. Reliable
// topics retransmit; the mission still covers the building and nobody is lost.
TEST(MissionTest, TenPercentPacketLossStillCoversTheBuilding) {
  const std::string out = OutDir("loss10");
  const std::string scenario = WriteScenario(out, 900.0);
  const auto wall_start = std::chrono::steady_clock::now();
  const MissionRun run =
      RunMission({"--scenario", scenario, "--headless", "--dds-loss", "10"}, out, Domain(82));
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  EXPECT_THAT(run.log, testing::HasSubstr("DDS packet loss 10 %"));
  Result<std::string> xml = io::ReadFileToString(out + "/cyclonedds_loss.xml");
  ASSERT_TRUE(xml.ok()) << xml.status().ToString();
  EXPECT_THAT(*xml, testing::HasSubstr("<XmitLossiness>100</XmitLossiness>"));
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  std::printf("10 %% loss: coverage %.3f, %.0f s wall\n", run.summary["coverage"].get<double>(),
              wall_s);
  EXPECT_GE(run.summary["coverage"].get<double>(), 0.95) << run.summary.dump(2);
  ASSERT_EQ(run.summary["robots"].size(), 3u);
  for (const json& r : run.summary["robots"]) EXPECT_FALSE(r["lost"].get<bool>()) << r.dump();
  ExpectNoOrphans(run.summary);
}

// Issue 18 §6: robot 1's radio is off for 60 simulated seconds, 20 s after the
// start (--cut-robot, minirex-node --radio-cut), domain 82. It keeps exploring
// on its own; when it is back the station asks for the keyframes it missed and
// ends with every keyframe of every robot.
TEST(MissionTest, RobotCutOffForAMinuteComesBackWithEveryKeyframe) {
  const std::string out = OutDir("radio_cut");
  const std::string scenario = WriteScenario(out, 900.0);
  const MissionRun run =
      RunMission({"--scenario", scenario, "--cut-robot", "1:20:60"}, out, Domain(82));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  EXPECT_GE(run.summary["coverage"].get<double>(), 0.95) << run.summary.dump(2);
  EXPECT_TRUE(run.summary["gcs"]["keyframes"]["complete"].get<bool>()) << run.summary.dump(2);
  Result<std::string> stats = io::ReadFileToString(out + "/robot_1/stats.json");
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  const json s = json::parse(*stats, nullptr, false);
  const int64_t held = s["radio_cut"]["keyframes_held"].get<int64_t>();
  std::printf(
      "radio cut: %lld keyframes held, %lld re-sent on %lld requests, %lld samples ignored\n",
      static_cast<long long>(held), static_cast<long long>(s["upload"]["sent"].get<int64_t>()),
      static_cast<long long>(s["upload"]["requests"].get<int64_t>()),
      static_cast<long long>(s["radio_cut"]["dropped_in"].get<int64_t>()));
  EXPECT_GT(held, 0) << s.dump(2);  // The cut happened while it recorded keyframes.
  EXPECT_GT(s["radio_cut"]["dropped_in"].get<int64_t>(), 0) << s.dump(2);
  EXPECT_GE(s["upload"]["sent"].get<int64_t>(), held) << s.dump(2);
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
  const auto t0 = std::chrono::steady_clock::now();
  const MissionRun run = RunMission({"--scenario", path, "--abort-after", "60"}, out, Domain(77),
                                    std::chrono::seconds(300));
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

// Issue 18 leftovers (helper harden3): 30 % loss on the fleet links only
// (--dds-loss: the nodes, the station and the runner lose 30 % of what they
// send; the simulator's on-board links, scans and odometry, lose nothing),
// domain 86. Short: 45 simulated seconds of 3 robots. Measured 2026-12-21 at
// load 10-22: 39-49 % coverage at the end (robots home by 43 s), nobody lost; the
// 5-robot, 10-room mission to the end: 99.0 % (docs/benchmarks.md).
TEST(MissionTest, ThirtyPercentLossOnTheFleetLinksStillExplores) {
  const std::string out = OutDir("loss30");
  const std::string scenario = WriteScenario(out, 45.0);
  const MissionRun run =
      RunMission({"--scenario", scenario, "--headless", "--dds-loss", "30"}, out, Domain(86));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  EXPECT_THAT(run.log, testing::HasSubstr("DDS packet loss 30 % on the fleet links"));
  Result<std::string> fleet = io::ReadFileToString(out + "/cyclonedds_loss.xml");
  ASSERT_TRUE(fleet.ok()) << fleet.status().ToString();
  EXPECT_THAT(*fleet, testing::HasSubstr("<XmitLossiness>300</XmitLossiness>"));
  Result<std::string> onboard = io::ReadFileToString(out + "/cyclonedds_onboard.xml");
  ASSERT_TRUE(onboard.ok()) << onboard.status().ToString();
  EXPECT_THAT(*onboard, testing::HasSubstr("<XmitLossiness>0</XmitLossiness>"));
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  const double coverage = run.summary["coverage"].get<double>();
  std::printf("30 %% loss on the fleet links, 45 s: coverage %.3f\n", coverage);
  // Before the split (loss on the sensor topics too) the fleet starved: 5 robots
  // reached 29 % by 62 s. Measured 0.46, 0.49, 0.46, 0.39 in four runs (load
  // 10-22): 0.33 leaves room for that spread.
  EXPECT_GE(coverage, 0.33) << run.summary.dump(2);
  EXPECT_EQ(run.summary["dropped_samples"].get<int64_t>(), 0);
  ASSERT_EQ(run.summary["robots"].size(), 3u);
  for (const json& r : run.summary["robots"]) EXPECT_FALSE(r["lost"].get<bool>()) << r.dump();
  ExpectNoOrphans(run.summary);
}

// Issue 18 leftovers (harden3): the simulator SIGKILLed at 15 s as a crash
// (--kill-sim-at), station on, domain 81. It is not restarted (a new one would
// put every body back at its start while the robots' maps go on): the runner
// says so, ends the mission as sim_crashed with exit code 1, stops everything,
// writes its outputs, and the station's mission does not stay "running".
TEST(MissionTest, CrashedSimulatorEndsTheMissionWithAClearOutcome) {
  const std::string out = OutDir("sim_crash");
  const std::string scenario = WriteScenario(out, 200.0);
  const MissionRun run =
      RunMission({"--scenario", scenario, "--kill-sim-at", "15"}, out, Domain(81));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_EQ(run.exit->kind, process::ChildExit::Kind::kExited) << run.exit->ToString();
  EXPECT_EQ(run.exit->exit_code, 1) << run.exit->ToString() << "\n" << run.log;
  EXPECT_THAT(run.log, testing::HasSubstr("--kill-sim-at: SIGKILL to the simulator"));
  EXPECT_THAT(run.log, testing::HasSubstr("the simulator is not restarted"));
  ASSERT_TRUE(run.summary.is_object()) << run.log;
  EXPECT_EQ(run.summary["outcome"], "sim_crashed") << run.log;
  const double coverage = run.summary["coverage"].get<double>();
  std::printf("simulator crash at 15 s: outcome %s, coverage %.3f\n",
              run.summary["outcome"].dump().c_str(), coverage);
  EXPECT_GT(coverage, 0.05) << "what the robots mapped before the crash is kept";
  for (int r = 0; r < 3; ++r) {
    const std::string journal = out + "/robot_" + std::to_string(r) + "/keyframes.kfj";
    ASSERT_TRUE(fs::exists(journal)) << journal;
    EXPECT_GT(fs::file_size(journal), 0u) << journal;
  }
  ASSERT_TRUE(run.summary.contains("gcs")) << run.log;
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const json mission = json::parse(
      Shell("unzip -p " + run.summary["gcs"]["bundle"].get<std::string>() + " '*/mission.json'"),
      nullptr, false);
  ASSERT_TRUE(mission.is_object());
  EXPECT_NE(mission["state"], "running");
  ExpectNoOrphans(run.summary);
}

// --- Issue 17 §3 (helper ddspath): reproducible lockstep missions, domain 88. ---

// The summary without what depends on the wall clock or the process: wall
// times, CPU, memory, pids, the DDS domain and the output folder's paths.
json WithoutWallClock(const json& j, const std::string& out) {
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    for (size_t at = s.find(out); at != std::string::npos; at = s.find(out))
      s.replace(at, out.size(), "OUT");
    return s;
  }
  if (j.is_array()) {
    json a = json::array();
    for (const json& e : j) a.push_back(WithoutWallClock(e, out));
    return a;
  }
  if (!j.is_object()) return j;
  json o = json::object();
  for (const auto& [key, value] : j.items()) {
    if (key.find("wall") != std::string::npos || key == "cpu_seconds" || key == "peak_memory_mb" ||
        key == "processes" || key == "real_time_factor" || key == "dds_domain" || key == "pid" ||
        // Lapses of a wall-clock liveliness lease (a stalled process on a loaded machine).
        key == "silences") {
      continue;
    }
    o[key] = WithoutWallClock(value, out);
  }
  return o;
}

std::string FileBytes(const std::string& path) {
  Result<std::string> text = io::ReadFileToString(path);
  EXPECT_TRUE(text.ok()) << path;
  return text.ok() ? *text : std::string();
}

// The same seed twice: the same summary.json (wall-clock fields aside) and
// byte-identical maps. A short mission (the time limit sends the robots home
// early), so that both runs fit in well under a minute. 30 simulated seconds:
// the robots are home at 23 s (with 24 s, since the start inside the building,
// one robot was still driving home when the time was up; with 36 s at 31 s,
// with 45 s at 43 s).
TEST(MissionTest, LockstepMissionIsReproducible) {
  const std::string first = OutDir("reproducible_1");
  const std::string second = OutDir("reproducible_2");
  const std::string scenario = WriteScenario(first, 30.0);
  const MissionRun a = RunMission({"--scenario", scenario, "--headless"}, first, Domain(88),
                                  std::chrono::seconds(240));
  const MissionRun b = RunMission({"--scenario", scenario, "--headless"}, second, Domain(88),
                                  std::chrono::seconds(240));
  ASSERT_TRUE(a.exit.has_value() && b.exit.has_value());
  ASSERT_TRUE(a.exit->clean()) << a.exit->ToString() << "\n" << a.log;
  ASSERT_TRUE(b.exit->clean()) << b.exit->ToString() << "\n" << b.log;
  ASSERT_TRUE(a.summary.is_object() && b.summary.is_object()) << a.log << b.log;
  EXPECT_EQ(a.summary["outcome"], "all_finished") << a.summary.dump(2);
  EXPECT_GT(a.summary["coverage"].get<double>(), 0.2) << a.summary.dump(2);
  const json sa = WithoutWallClock(a.summary, first);
  const json sb = WithoutWallClock(b.summary, second);
  EXPECT_EQ(sa, sb) << "differences (RFC 6902): " << json::diff(sa, sb).dump(2);
  EXPECT_TRUE(FileBytes(first + "/merged_map.pgm") == FileBytes(second + "/merged_map.pgm"))
      << "merged_map.pgm differs";
  for (int r = 0; r < 3; ++r) {
    const std::string map = "/robot_" + std::to_string(r) + "/map.pgm";
    EXPECT_TRUE(FileBytes(first + map) == FileBytes(second + map)) << map << " differs";
    const std::string trajectory = "/robot_" + std::to_string(r) + "/trajectory.txt";
    EXPECT_TRUE(FileBytes(first + trajectory) == FileBytes(second + trajectory))
        << trajectory << " differs";
  }
  ExpectNoOrphans(a.summary);
  ExpectNoOrphans(b.summary);
}

// Issue 19 leftovers (helper interop2): a goal sent over DDS — a GoalCommand,
// what cartomatic-ros2-bridge forwards from rt/robotN/goal_pose — moves the
// robot there with its planner; it reports the goal as its target and then
// explores again (docs/node.md "Operator goals"). A goal outside the map is
// refused with the reason in its state. One robot, lockstep, aborted at 70
// simulated seconds; every wait is budgeted in simulated time (the robot's
// RobotState stamps) with a generous wall cap. Domain 91.
TEST(MissionTest, RobotDrivesToAGoalSentOverDds) {
  const std::string out = OutDir("operator_goal");
  fs::create_directories(out);
  const json scenario = {
      {"building",
       {{"rooms", 6}, {"length", 18.0}, {"resolution", 0.05}, {"seed", 3}, {"wall_cells", 3}}},
      {"robots", 1},
      {"speed", 0.0},
      {"seed", 1},
      {"time_limit_s", 600.0},
      {"strategy", "minpos"}};
  const std::string path = out + "/../operator_goal_scenario.json";
  ASSERT_TRUE(io::WriteFileAtomically(path, scenario.dump(2)).ok());
  const int domain = Domain(91);

  struct Seen {
    double t = 0.0;
    RobotStatus status;
  };
  std::vector<Seen> history;  // Robot 0's states, in arrival order.
  std::optional<Eigen::Vector2d> goal;
  double goal_sent_t = 0.0, goal_acked_t = -1.0, reached_t = -1.0, closest = 1e9;
  bool reported_reached = false, refused = false, exploring_after_refusal = false;
  std::string refusal;
  auto drive = [&](process::ProcessGroup&, const std::string&) {
    Result<dds::Participant> participant = dds::Participant::Create(domain);
    ASSERT_TRUE(participant.ok()) << participant.status().ToString();
    using Endpoints = dds::Endpoints<dds::Reads<cartomatic_msgs_RobotState>,
                                     dds::Writes<cartomatic_msgs_GoalCommand>>;
    Result<std::unique_ptr<Endpoints>> e = Endpoints::Create(*participant);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    auto send = [&](double x, double y) {
      cartomatic_msgs_GoalCommand g{};
      g.robot_id = 0;
      g.x = x;
      g.y = y;
      EXPECT_TRUE((*e)->writer<cartomatic_msgs_GoalCommand>().Write(g).ok());
    };
    // Polls robot 0's states until `done` (true) or `budget_s` simulated
    // seconds past `from_t`, or the wall cap (a loaded machine is slower, the
    // outcome is not).
    auto poll = [&](double from_t, double budget_s, const std::function<bool(const Seen&)>& done) {
      const auto cap = std::chrono::steady_clock::now() + std::chrono::seconds(240);
      while (std::chrono::steady_clock::now() < cap) {
        auto states = (*e)->reader<cartomatic_msgs_RobotState>().Take();
        if (!states.ok()) return false;
        for (size_t i = 0; i < states->size(); ++i) {
          if (!states->info(i).valid_data) continue;
          Result<RobotStatus> st = dds::FromMessage(states->data(i), dds::MessageLimits{});
          if (!st.ok() || st->robot != 0) continue;
          history.push_back({ToSeconds(st->stamp), *st});
          if (done(history.back())) return true;
          if (history.back().t > from_t + budget_s) return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      return false;
    };
    // The goal: the earliest place the robot has been that is >= 2.5 m from
    // where it is at 15 s or later (mapped and free: it stood there).
    ASSERT_TRUE(poll(0.0, 45.0, [&](const Seen& s) {
      if (s.t < 15.0 || s.status.mode != RobotMode::kExploring) return false;
      for (const Seen& h : history) {
        if (h.t < 1.0) continue;
        if ((h.status.pose.translation() - s.status.pose.translation()).norm() >= 2.5) {
          goal = h.status.pose.translation();
          goal_sent_t = s.t;
          return true;
        }
      }
      return false;
    })) << "robot 0 did not explore 2.5 m away from an earlier place by 45 s";
    send(goal->x(), goal->y());
    // Its target is the goal (re-sent each simulated second until it is).
    double resent_t = goal_sent_t;
    ASSERT_TRUE(poll(goal_sent_t, 10.0, [&](const Seen& s) {
      if (s.status.target && (*s.status.target - *goal).norm() < 0.01 &&
          s.status.detail.find("operator goal") != std::string::npos) {
        goal_acked_t = s.t;
        return true;
      }
      if (s.t > resent_t + 1.0) {
        send(goal->x(), goal->y());
        resent_t = s.t;
      }
      return false;
    })) << "robot 0 did not take the goal within 10 simulated seconds";
    poll(goal_acked_t, 40.0, [&](const Seen& s) {
      closest = std::min(closest, (s.status.pose.translation() - *goal).norm());
      if (s.status.detail.find("reached") != std::string::npos) reported_reached = true;
      if (closest < 0.5 && reached_t < 0) reached_t = s.t;
      return reported_reached && reached_t >= 0;
    });
    // Far outside the building: refused, and the robot goes on exploring.
    const double refused_from = history.empty() ? 0.0 : history.back().t;
    send(500.0, 500.0);
    refused = poll(refused_from, 10.0, [&](const Seen& s) {
      if (s.status.detail.find("refused") == std::string::npos) return false;
      refusal = s.status.detail;
      exploring_after_refusal = s.status.mode == RobotMode::kExploring;
      return true;
    });
  };
  const auto wall0 = std::chrono::steady_clock::now();
  const MissionRun run = RunMission({"--scenario", path, "--headless", "--abort-after", "70"}, out,
                                    domain, std::chrono::seconds(300), drive);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  ASSERT_TRUE(goal.has_value()) << run.log;
  std::printf(
      "operator goal (%.2f, %.2f) sent at %.1f s, taken at %.1f s, within 0.5 m at %.1f s "
      "(closest %.2f m); refusal: '%s'; wall %.1f s\n",
      goal->x(), goal->y(), goal_sent_t, goal_acked_t, reached_t, closest, refusal.c_str(), wall);
  EXPECT_GE(goal_acked_t, 0.0) << run.log;
  EXPECT_LT(closest, 0.5) << "the robot never came within 0.5 m of the goal\n" << run.log;
  EXPECT_TRUE(reported_reached) << "no state said the goal was reached\n" << run.log;
  // Budget: 40 simulated seconds from taking the goal (2.5 m or more away).
  EXPECT_GE(reached_t, 0.0);
  EXPECT_TRUE(refused) << "the goal at (500, 500) was not refused\n" << run.log;
  EXPECT_THAT(refusal, testing::HasSubstr("outside the fleet's map"));
  EXPECT_TRUE(exploring_after_refusal) << refusal;
  Result<std::string> node_log = io::ReadFileToString(out + "/logs/robot_0.log");
  ASSERT_TRUE(node_log.ok()) << node_log.status().ToString();
  EXPECT_THAT(*node_log, testing::HasSubstr("goal (500.00, 500.00): OUT_OF_RANGE"));
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  ExpectNoOrphans(run.summary);
}

}  // namespace cartomatic
