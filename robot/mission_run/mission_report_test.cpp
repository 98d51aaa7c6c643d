// The mission report from a hand-fed supervisor: one robot in a 4 m x 4 m
// room maps it (two tiles), drives 1 m with a known estimation error and ends
// done; its process was killed, so its own files are missing.
#include "robot/mission_run/mission_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "robot/sim/test_worlds.h"
#include "shared/io/file_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::mission_run {
namespace {

using ::cartomatic::testing::IsOk;
using nlohmann::json;
using ::testing::Contains;
using ::testing::DoubleNear;

class Quiet : public mission::SupervisorActions {
 public:
  Status Publish(const MissionCommand&) override { return Status::Ok(); }
  Status RequestStart(const MissionCommand&, int) override { return Status::Ok(); }
  Status RequestAbort(uint32_t) override { return Status::Ok(); }
  void PromptOperator() override {}
  void KillRobot(int) override {}
  void Note(const std::string&) override {}
};

// The room as the robot's level-1 tiles (0.1 m, two floor-plan cells a side):
// a wall where the floor plan has one, free inside, unknown beyond.
MapTile RoomTile(const Grid2D<uint8_t>& room, int tx) {
  MapTile t;
  t.key = TileKey{tx, 0};
  t.level = 1;
  t.version = 1;
  t.resolution = 0.1;
  t.cells.fill(kUnknownCell);
  for (int j = 0; j < kTileSize; ++j) {
    for (int i = 0; i < kTileSize; ++i) {
      bool inside = false, wall = false;
      for (int dj = 0; dj < 2; ++dj) {
        for (int di = 0; di < 2; ++di) {
          const CellIndex c(2 * (tx * kTileSize + i) + di, 2 * j + dj);
          if (!room.limits().Contains(c)) continue;
          inside = true;
          wall = wall || room.at(c) >= 50;
        }
      }
      if (inside) t.cells[j * kTileSize + i] = wall ? 100 : 0;
    }
  }
  return t;
}

std::string Read(const std::string& path) {
  Result<std::string> text = io::ReadFileToString(path);
  return text.ok() ? *text : "";
}

TEST(MissionReport, WritesTheMapsTrajectoriesCoverageAndSummary) {
  const std::string out = cartomatic::testing::TempDir();
  std::filesystem::create_directories(out + "/trajectories");
  sim_dds::LoadedScenario world;
  world.scenario.robots = 1;
  world.occupancy = sim::testing::BoxRoom(4.0, 4.0, 0.05);
  world.starts = {Pose2(1.0, 1.0, 0.0)};
  world.source = "box room";

  Quiet quiet;
  ManualClock wall;
  mission::MissionSupervisorOptions options;
  options.monitor.robots = 1;
  options.monitor.coverage_period = std::chrono::seconds(1);
  Grid2D<uint8_t> reachable(world.occupancy.limits(), 0);
  for (size_t i = 0; i < reachable.data().size(); ++i) {
    reachable.data()[i] = world.occupancy.data()[i] == 0 ? 1 : 0;
  }
  mission::MissionSupervisor supervisor(std::move(reachable), options, &quiet, &wall);

  auto report = [&](double t, RobotMode mode, double x) {
    supervisor.OnClock(TimeFromSeconds(t));
    mission::RobotReport r;
    r.robot = 0;
    r.stamp = TimeFromSeconds(t);
    r.mode = mode;
    r.pose = Pose2(x + 0.1, 1.0, 0.0);  // 0.1 m off the truth.
    r.distance = x - 1.0;
    // Lost from 1.5 s to 2.5 s (two reports lost), then relocalised.
    r.localisation = t >= 1.5 && t < 2.5 ? LocalisationState::kLost : LocalisationState::kOk;
    ASSERT_THAT(supervisor.OnRobotReport(r), IsOk());
    ASSERT_THAT(supervisor.OnGroundTruth(0, {TimeFromSeconds(t), Pose2(x, 1.0, 0.0)}), IsOk());
    supervisor.Step();
  };
  report(0.0, RobotMode::kIdle, 1.0);
  ASSERT_TRUE(supervisor.monitor().started());
  ASSERT_THAT(supervisor.OnMapTile(0, RoomTile(world.occupancy, 0)), IsOk());
  for (int k = 1; k <= 10; ++k) report(0.5 * k, RobotMode::kExploring, 1.0 + 0.1 * k);
  wall.Advance(std::chrono::seconds(2));
  report(5.5, RobotMode::kDone, 2.0);
  ASSERT_TRUE(supervisor.over());
  supervisor.Close();

  ChildRecord robot;
  robot.name = "robot_0";
  robot.role = ChildRecord::Role::kRobot;
  robot.robot = 0;
  robot.pid = 42;
  robot.cpu_seconds = 1.5;
  robot.peak_rss_mib = 48.5;
  robot.exit = process::ChildExit{"robot_0", 42, process::ChildExit::Kind::kSignaled, 0, SIGKILL};
  robot.exited_during_mission = true;
  robot.killed_by_test = true;
  std::vector<ReceivedBytes> received(1);
  received[0].Add("cartomatic/RobotState", 100);
  received[0].Add("cartomatic/RobotState", 100);
  dds::DropCounter drops;

  MissionReportInput in;
  in.world = &world;
  in.out_dir = out;
  in.domain = 9;
  in.supervisor = &supervisor;
  in.processes = {&robot};
  in.received = &received;
  in.drops = &drops;
  in.wall_seconds = 3.0;
  in.reachable_m2 = 16.0;
  Result<ReportResult> result = WriteMissionReport(in);
  ASSERT_THAT(result, IsOk());
  EXPECT_TRUE(result->merged_map);
  EXPECT_THAT(result->missing_robot_files, Contains("robot_0/stats.json"));

  for (const char* f : {"merged_map.pgm", "merged_map.yaml", "merged_map.png", "coverage.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  // One line per report after the start, "timestamp x y theta".
  std::istringstream estimated(Read(out + "/trajectories/robot_0_estimated.txt"));
  int lines = 0;
  for (std::string line; std::getline(estimated, line);)
    lines += line.empty() || line[0] == '#' ? 0 : 1;
  EXPECT_EQ(lines, 11);
  const std::string csv = Read(out + "/coverage.csv");
  EXPECT_EQ(csv.rfind("time_s,coverage,known_cells\n", 0), 0u) << csv;

  const json summary = json::parse(Read(out + "/summary.json"));
  EXPECT_EQ(summary["outcome"], "all_finished");
  EXPECT_TRUE(summary["failure"].is_null());
  EXPECT_EQ(summary["dds_domain"], 9);
  EXPECT_EQ(summary["scenario"]["source"], "box room");
  EXPECT_DOUBLE_EQ(summary["mission_sim_seconds"].get<double>(), 5.5);
  EXPECT_DOUBLE_EQ(summary["mission_wall_seconds"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(summary["real_time_factor"].get<double>(), 2.75);
  // The whole room is in the tile: (nearly) all of the reachable area is known.
  EXPECT_GT(summary["coverage"].get<double>(), 0.95);
  EXPECT_TRUE(summary["time_to_90_s"].is_number());
  EXPECT_GT(summary["map_accuracy"]["precision"].get<double>(), 0.8);
  EXPECT_GT(summary["map_accuracy"]["recall"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(summary["reachable_area_m2"].get<double>(), 16.0);

  EXPECT_EQ(summary["localisation_verdict"], "robots 0 were lost and relocalised");
  EXPECT_TRUE(summary["localisation_ok"].get<bool>());
  const json& r = summary["robots"][0];
  EXPECT_EQ(r["localisation"]["losses"], 1);
  EXPECT_DOUBLE_EQ(r["localisation"]["time_lost_s"].get<double>(), 1.0);
  EXPECT_TRUE(r["localisation"]["recovered"].get<bool>());
  EXPECT_EQ(r["localisation"]["state"], "ok");
  EXPECT_EQ(r["final_state"], "done");
  EXPECT_THAT(r["trajectory_rmse_m"].get<double>(), DoubleNear(0.1, 1e-6));
  EXPECT_THAT(r["distance_truth_m"].get<double>(), DoubleNear(1.0, 1e-6));
  EXPECT_EQ(r["dds"]["source"], "received by the mission (no stats.json)");
  EXPECT_EQ(r["dds"]["topics"]["cartomatic/RobotState"]["samples"], 2);
  EXPECT_DOUBLE_EQ(r["cpu_seconds"].get<double>(), 1.5);

  const json& p = summary["processes"][0];
  EXPECT_EQ(p["name"], "robot_0");
  EXPECT_EQ(p["signal"], "SIGKILL");
  EXPECT_TRUE(p["killed_by_test"].get<bool>());
  EXPECT_DOUBLE_EQ(p["cpu_percent_of_wall"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(p["peak_rss_mib"].get<double>(), 48.5);
  EXPECT_EQ(summary["missing_robot_files"].size(), 5u);
}

TEST(MissionReport, ASummaryWithoutAStartSaysWhatHappened) {
  sim_dds::LoadedScenario world;
  world.scenario.robots = 2;
  world.occupancy = sim::testing::BoxRoom(2.0, 2.0, 0.05);
  world.source = "box room";
  Quiet quiet;
  ManualClock wall;
  mission::MissionSupervisorOptions options;
  options.monitor.robots = 2;
  mission::MissionSupervisor supervisor(Grid2D<uint8_t>(world.occupancy.limits(), 1), options,
                                        &quiet, &wall);
  wall.Advance(std::chrono::seconds(200));
  supervisor.Step();  // Nobody came up.
  std::vector<ReceivedBytes> received(2);
  dds::DropCounter drops;
  MissionReportInput in;
  in.world = &world;
  in.supervisor = &supervisor;
  in.received = &received;
  in.drops = &drops;
  in.failure = supervisor.failure();
  const json summary = MissionSummary(in);
  EXPECT_EQ(summary["outcome"], "startup_failed");
  EXPECT_THAT(summary["failure"].get<std::string>(), ::testing::HasSubstr("robot_1 (silent)"));
  EXPECT_EQ(summary["robots"].size(), 2u);
  EXPECT_EQ(summary["coverage"], 0.0);
  EXPECT_FALSE(summary.contains("gcs"));
}

}  // namespace
}  // namespace cartomatic::mission_run
