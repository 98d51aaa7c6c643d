// Multi-process tests of `cartomatic mission` (issue 5 §5): the built
// cartomatic, cartomatic-sim and minirex-node (found next to this test) run a
// whole mission in lockstep on a generated 6-room building with 3 robots, so
// the simulated outcome does not depend on the machine's speed. This file: the
// runner (coverage, abort, interrupt, a bad scenario, localisation), faults
// (a killed robot, packet loss, a robot cut off, a crashed simulator),
// reproducibility and an operator goal over DDS. The station's cases are in
// mission_station_test.cpp, the RGB-D and object products' in
// mission_products_test.cpp; what they share in mission_fixture.h.
#include <gmock/gmock.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "shared/dds/conversions.h"  // Issue 19 (interop2): the goal over DDS.
#include "shared/dds/endpoints.h"
#include "shared/dds/participant.h"
#include "shared/io/file_util.h"
#include "shared/process/process_group.h"
#include "tests/mission_fixture.h"

namespace cartomatic {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace mission_test;  // NOLINT(build/namespaces): the cases' shared vocabulary.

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

}  // namespace
}  // namespace cartomatic
