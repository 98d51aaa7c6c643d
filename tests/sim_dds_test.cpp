// Multi-process test of `cartomatic-sim run` (docs/simulator.md, docs/protocol.md
// "Lockstep"): the test process spawns the built simulator on a small generated
// building, subscribes to its topics and plays the robot nodes, answering
// SimClock with TrackCommand. Budgets are in simulated time; wall-time limits
// are generous timeouts, never the thing asserted.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "shared/core/time.h"
#include "shared/dds/conversions.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/process/process_group.h"
#include "shared/testing/test_data.h"

namespace cartomatic {
namespace {

using nlohmann::json;
using Steady = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr Duration kPeriod = std::chrono::milliseconds(50);  // The simulator's control period.

std::string SimBinary() {
  return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "cartomatic-sim")
      .string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh folder for one test's files.
std::string TestDir(const std::string& name) {
  // The process's folder under the project's temp root, removed at exit when
  // every test passed (shared/testing/test_data.h).
  const std::filesystem::path dir = std::filesystem::path(cartomatic::testing::TempDir()) / name;
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string WriteText(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// A small building: 4 rooms along a 16 m corridor.
const char* kScenario = R"({"building": {"rooms": 4, "length": 16}, "robots": 2,
                           "time_limit_s": 600, "seed": 5})";

// Plays the robot nodes: every topic of the simulator read on the test's
// thread (DdsLoop::RunOnce), SimClock answered by `on_clock`.
class FakeFleet {
 public:
  explicit FakeFleet(uint32_t domain) {
    participant_.emplace(Must(dds::Participant::Create(domain)));
    const dds::Participant& p = *participant_;
    clock_topic_.emplace(Must(dds::Topic<cartomatic_msgs_SimClock>::Create(p)));
    truth_topic_.emplace(Must(dds::Topic<cartomatic_msgs_GroundTruthPose>::Create(p)));
    command_topic_.emplace(Must(dds::Topic<cartomatic_msgs_TrackCommand>::Create(p)));
    clock_reader_.emplace(Must(dds::Reader<cartomatic_msgs_SimClock>::Create(p, *clock_topic_)));
    truth_reader_.emplace(
        Must(dds::Reader<cartomatic_msgs_GroundTruthPose>::Create(p, *truth_topic_)));
    command_writer_.emplace(
        Must(dds::Writer<cartomatic_msgs_TrackCommand>::Create(p, *command_topic_)));
    loop_ = Must(dds::DdsLoop::Create(p, nullptr));
    EXPECT_TRUE(loop_
                    ->Subscribe(&*clock_reader_,
                                [this](const dds::SimClockState& c) {
                                  clocks_.push_back(c);
                                  if (on_clock) on_clock(c);
                                })
                    .ok());
    // Issue 17 §1: the sensors are one topic per robot (shared/dds/topic_names.h).
    for (int r = 0; r < kRobots; ++r) {
      scan_topic_[r].emplace(Must(dds::Topic<cartomatic_msgs_LaserScan>::Create(p, {}, r)));
      odom_topic_[r].emplace(Must(dds::Topic<cartomatic_msgs_TrackOdometry>::Create(p, {}, r)));
      scan_reader_[r].emplace(
          Must(dds::Reader<cartomatic_msgs_LaserScan>::Create(p, *scan_topic_[r])));
      odom_reader_[r].emplace(
          Must(dds::Reader<cartomatic_msgs_TrackOdometry>::Create(p, *odom_topic_[r])));
      EXPECT_TRUE(loop_
                      ->Subscribe(&*scan_reader_[r],
                                  [this, r](const dds::RobotSample<LaserScan>& s) {
                                    EXPECT_EQ(s.robot_id, r) << "on robot " << r << "'s topic";
                                    ++scans[s.robot_id];
                                    EXPECT_EQ(s.data.ranges.size(), 1081u);
                                  })
                      .ok());
      EXPECT_TRUE(loop_
                      ->Subscribe(&*odom_reader_[r],
                                  [this, r](const dds::RobotSample<TrackOdometry>& o) {
                                    EXPECT_EQ(o.robot_id, r) << "on robot " << r << "'s topic";
                                    ++odometry[o.robot_id];
                                  })
                      .ok());
    }
    EXPECT_TRUE(loop_
                    ->Subscribe(&*truth_reader_,
                                [this](const dds::RobotSample<dds::StampedPose>& t) {
                                  if (!first_truth.contains(t.robot_id))
                                    first_truth[t.robot_id] = t.data;
                                  truth[t.robot_id] = t.data;
                                })
                    .ok());
  }

  // Pumps DDS until pred() holds or `timeout` (wall) passes; returns pred().
  bool PumpUntil(const std::function<bool()>& pred, milliseconds timeout = milliseconds(20000)) {
    const Steady::time_point deadline = Steady::now() + timeout;
    while (!pred()) {
      if (Steady::now() >= deadline) return pred();
      EXPECT_TRUE(loop_->RunOnce(milliseconds(10)).ok());
    }
    return true;
  }
  // Pumps for `span` (wall) whatever happens: only for "nothing must happen" windows.
  void PumpFor(milliseconds span) {
    PumpUntil([] { return false; }, span);
  }

  // Sends unchecked (NaN and unknown ids included).
  void Send(int robot, double left, double right, Time stamp) {
    EXPECT_TRUE(
        command_writer_->Write(dds::ToMessage(robot, dds::TrackCommand{stamp, left, right})).ok());
  }

  bool SimMatched() const {
    return command_writer_->MatchedReaders() > 0 && clock_reader_->MatchedWriters() > 0;
  }
  const std::vector<dds::SimClockState>& clocks() const { return clocks_; }
  Time last_stamp() const { return clocks_.empty() ? Time::min() : clocks_.back().stamp; }

  std::function<void(const dds::SimClockState&)> on_clock;
  std::map<int, int> scans, odometry;
  std::map<int, dds::StampedPose> truth, first_truth;

 private:
  template <typename T>
  static T Must(Result<T> r) {
    if (!r.ok()) {
      ADD_FAILURE() << r.status().ToString();
      std::abort();
    }
    return std::move(r).value();
  }

  std::optional<dds::Participant> participant_;
  std::optional<dds::Topic<cartomatic_msgs_SimClock>> clock_topic_;
  static constexpr int kRobots = 2;  // kScenario's.
  std::array<std::optional<dds::Topic<cartomatic_msgs_LaserScan>>, kRobots> scan_topic_;
  std::array<std::optional<dds::Topic<cartomatic_msgs_TrackOdometry>>, kRobots> odom_topic_;
  std::optional<dds::Topic<cartomatic_msgs_GroundTruthPose>> truth_topic_;
  std::optional<dds::Topic<cartomatic_msgs_TrackCommand>> command_topic_;
  std::optional<dds::Reader<cartomatic_msgs_SimClock>> clock_reader_;
  std::array<std::optional<dds::Reader<cartomatic_msgs_LaserScan>>, kRobots> scan_reader_;
  std::array<std::optional<dds::Reader<cartomatic_msgs_TrackOdometry>>, kRobots> odom_reader_;
  std::optional<dds::Reader<cartomatic_msgs_GroundTruthPose>> truth_reader_;
  std::optional<dds::Writer<cartomatic_msgs_TrackCommand>> command_writer_;
  std::unique_ptr<dds::DdsLoop> loop_;
  std::vector<dds::SimClockState> clocks_;
};

double Distance(const dds::StampedPose& a, const dds::StampedPose& b) {
  return (a.pose.translation() - b.pose.translation()).norm();
}

TEST(SimDdsTest, LockstepSensorsCommandsWatchdogAndShutdown) {
  constexpr uint32_t kDomain = 40;
  const std::string dir = TestDir("lockstep");
  const std::string scenario = WriteText(dir, "scenario.json", kScenario);
  const std::string stats = dir + "/stats.json";
  FakeFleet fleet(kDomain);
  process::ProcessGroup group;
  ASSERT_TRUE(group
                  .Spawn({.name = "sim",
                          .argv = {SimBinary(), "run", "--scenario", scenario, "--domain",
                                   std::to_string(kDomain), "--stats", stats, "--lockstep-timeout",
                                   "1", "--attach-timeout", "30"},
                          .log_path = dir + "/sim.log"})
                  .ok());

  // 1. Hold: the clock stays at 0 (paused) until both robots are attached.
  ASSERT_TRUE(fleet.PumpUntil([&] { return fleet.SimMatched() && !fleet.clocks().empty(); }))
      << ReadAll(dir + "/sim.log");
  EXPECT_EQ(fleet.clocks().back().stamp, Time());
  EXPECT_TRUE(fleet.clocks().back().paused);
  fleet.on_clock = [&](const dds::SimClockState& c) { fleet.Send(0, 0.0, 0.0, c.stamp); };
  size_t seen = fleet.clocks().size();
  ASSERT_TRUE(fleet.PumpUntil([&] { return fleet.clocks().size() >= seen + 3; }));
  for (const dds::SimClockState& c : fleet.clocks()) EXPECT_EQ(c.stamp, Time()) << "held at 0";

  // 2. Both answer: robot 0 drives forward, robot 1 stands. The simulator
  //    never runs more than one period past the slower robot's answer.
  Time answered[2] = {Time(), Time()};
  int violations = 0;
  bool answer[2] = {true, true};
  double forward = 0.3;
  fleet.on_clock = [&](const dds::SimClockState& c) {
    if (!c.paused && c.stamp > std::min(answered[0], answered[1]) + kPeriod && answer[0] &&
        answer[1]) {
      ++violations;
    }
    if (answer[0]) {
      fleet.Send(0, forward, forward, c.stamp);
      answered[0] = std::max(answered[0], c.stamp);
    }
    if (answer[1]) {
      fleet.Send(1, 0.0, 0.0, c.stamp);
      answered[1] = std::max(answered[1], c.stamp);
    }
  };
  fleet.Send(1, 0.0, 0.0, Time());  // Robot 1 attaches: the hold ends.
  const Steady::time_point lockstep_start = Steady::now();
  ASSERT_TRUE(fleet.PumpUntil([&] { return fleet.last_stamp() >= TimeFromSeconds(2.0); }))
      << ReadAll(dir + "/sim.log");
  const double lockstep_wall =
      std::chrono::duration<double>(Steady::now() - lockstep_start).count();
  std::printf("lockstep with two answering robots: %.2f simulated s in %.2f wall s (%.1fx)\n",
              ToSeconds(fleet.last_stamp()), lockstep_wall,
              ToSeconds(fleet.last_stamp()) / lockstep_wall);
  EXPECT_EQ(violations, 0);
  for (int r = 0; r < 2; ++r) {
    EXPECT_GT(fleet.scans[r], 0) << "robot " << r;
    EXPECT_GT(fleet.odometry[r], 0) << "robot " << r;
    ASSERT_TRUE(fleet.truth.contains(r)) << "robot " << r;
  }
  ASSERT_TRUE(fleet.PumpUntil([&] { return fleet.truth[0].stamp >= TimeFromSeconds(2.0); }));
  EXPECT_GT(Distance(fleet.truth[0], fleet.first_truth[0]), 0.3) << "robot 0 drove forward";
  EXPECT_LT(Distance(fleet.truth[1], fleet.first_truth[1]), 0.01) << "robot 1 stood still";

  // 3. A withheld answer holds the clock (well within the 1 s timeout).
  answer[0] = answer[1] = false;
  seen = fleet.clocks().size();
  ASSERT_TRUE(fleet.PumpUntil([&] { return fleet.clocks().size() > seen; }));
  const Time held = fleet.last_stamp();
  fleet.PumpFor(milliseconds(300));
  EXPECT_EQ(fleet.last_stamp(), held) << "advanced past an unanswered clock";
  answer[0] = answer[1] = true;
  fleet.Send(0, forward, forward, held);
  fleet.Send(1, 0.0, 0.0, held);
  answered[0] = answered[1] = held;
  ASSERT_TRUE(fleet.PumpUntil([&] { return fleet.last_stamp() > held; }));

  // 4. Robot 1 stops answering (its node died): after the lockstep timeout the
  //    simulator goes on with robot 0 alone.
  answer[1] = false;
  const Time silent = fleet.last_stamp();
  ASSERT_TRUE(fleet.PumpUntil([&] {
    return fleet.last_stamp() >= silent + std::chrono::seconds(1);
  })) << ReadAll(dir + "/sim.log");

  // 5. Robot 0 stops too: its tracks stop by the watchdog, and malformed
  //    commands are dropped while the simulator keeps running.
  answer[0] = false;
  const Time stopped = fleet.last_stamp();
  fleet.Send(0, std::numeric_limits<double>::quiet_NaN(), 0.0, stopped);
  fleet.Send(7, 0.1, 0.1, stopped);
  fleet.Send(-1, 0.1, 0.1, stopped);
  ASSERT_TRUE(fleet.PumpUntil(
      [&] { return fleet.truth[0].stamp >= stopped + std::chrono::milliseconds(1500); }));
  const dds::StampedPose settled = fleet.truth[0];
  ASSERT_TRUE(fleet.PumpUntil(
      [&] { return fleet.truth[0].stamp >= stopped + std::chrono::milliseconds(3000); }));
  EXPECT_LT(Distance(fleet.truth[0], settled), 0.005) << "the watchdog stopped robot 0";
  EXPECT_GT(Distance(settled, fleet.first_truth[0]), 0.3);

  // 6. SIGTERM: a clean exit, with the statistics written.
  const Steady::time_point term = Steady::now();
  ASSERT_TRUE(group.Kill("sim", SIGTERM).ok());
  std::optional<process::ChildExit> exit = group.WaitAny(std::chrono::seconds(5));
  ASSERT_TRUE(exit.has_value()) << "no exit within 5 s of SIGTERM";
  EXPECT_TRUE(exit->clean()) << exit->ToString() << "\n" << ReadAll(dir + "/sim.log");
  EXPECT_LT(Steady::now() - term, std::chrono::seconds(3));

  const json s = json::parse(ReadAll(stats));
  EXPECT_EQ(s["mode"], "lockstep");
  EXPECT_EQ(s["stop_reason"], "signal");
  EXPECT_EQ(s["dropped_samples"]["cartomatic/TrackCommand"]["count"], 3) << s.dump(2);
  EXPECT_GT(s["robots"][0]["distance_m"].get<double>(), 0.3);
  EXPECT_LT(s["robots"][1]["distance_m"].get<double>(), 0.01);
  EXPECT_GE(s["robots"][1]["lockstep_timeouts"].get<int>(), 1);
  EXPECT_GT(s["bytes_written"]["cartomatic/LaserScan"]["samples"].get<int>(), 0);
  EXPECT_GT(s["real_time_factor"].get<double>(), 0.0);
  std::printf("lockstep run: %s\n", s.dump().c_str());
}

TEST(SimDdsTest, FreeRunIsPacedAndStopsAfterTheDuration) {
  constexpr uint32_t kDomain = 41;
  const std::string dir = TestDir("free_run");
  // The same scenario in YAML.
  const std::string scenario = WriteText(dir, "scenario.yaml",
                                         "building: {rooms: 4, length: 16}\n"
                                         "robots: 2\n"
                                         "time_limit_s: 600\n"
                                         "seed: 5\n");
  const std::string stats = dir + "/stats.json";
  process::ProcessGroup group;
  ASSERT_TRUE(group
                  .Spawn({.name = "sim",
                          .argv = {SimBinary(), "run", "--scenario", scenario, "--domain",
                                   std::to_string(kDomain), "--speed", "10", "--duration", "1",
                                   "--stats", stats},
                          .log_path = dir + "/sim.log"})
                  .ok());
  std::optional<process::ChildExit> exit = group.WaitAny(std::chrono::seconds(20));
  ASSERT_TRUE(exit.has_value());
  EXPECT_TRUE(exit->clean()) << exit->ToString() << "\n" << ReadAll(dir + "/sim.log");
  const json s = json::parse(ReadAll(stats));
  EXPECT_EQ(s["mode"], "free_run");
  EXPECT_EQ(s["stop_reason"], "duration");
  EXPECT_DOUBLE_EQ(s["simulated_s"].get<double>(), 1.0);
  EXPECT_EQ(s["robots"].size(), 2u);
  EXPECT_EQ(s["seed"], 5);
  EXPECT_LE(s["real_time_factor"].get<double>(), 10.5) << "paced at 10x at most";
}

struct BadRun {
  std::string scenario;            // File contents; empty = no --scenario.
  std::vector<std::string> flags;  // Extra flags.
  std::string message;             // Expected on stderr.
};

TEST(SimDdsTest, BadScenarioOrFlagExitsTwoWithAMessage) {
  const std::vector<BadRun> runs = {
      {R"({"robots": 40})", {}, "robots must be 1..32, got 40"},
      {R"({"robots": 2, "robot_count": 2})", {}, "unknown key 'robot_count'"},
      {R"({"robots": 1, "map": "no_such_map.yaml"})", {}, "no_such_map.yaml"},
      {R"({"robots": 1, "building": {"rooms": 4, "length": 16}, "starts": [[0.0, 0.0, 0.0]]})",
       {},
       "start of robot 0 (0, 0)"},
      {R"({"robots": 1,)", {}, "scenario.json"},
      {R"({"robots": 1})", {"--speed", "-3"}, "--speed"},
      {R"({"robots": 2, "starts": [[1, 1, 0], [2, 1, 0]]})",
       {"--robots", "3"},
       "starts has 2 poses for 3 robots"},
  };
  const std::string dir = TestDir("bad");
  process::ProcessGroup group;
  for (size_t k = 0; k < runs.size(); ++k) {
    const std::string scenario = WriteText(dir, "scenario.json", runs[k].scenario);
    std::vector<std::string> argv = {SimBinary(), "run", "--scenario", scenario, "--domain", "42"};
    argv.insert(argv.end(), runs[k].flags.begin(), runs[k].flags.end());
    const std::string log = dir + "/run" + std::to_string(k) + ".log";
    ASSERT_TRUE(group.Spawn({.name = "sim", .argv = argv, .log_path = log}).ok());
    std::optional<process::ChildExit> exit = group.WaitAny(std::chrono::seconds(20));
    ASSERT_TRUE(exit.has_value()) << runs[k].message;
    EXPECT_EQ(exit->kind, process::ChildExit::Kind::kExited) << exit->ToString();
    EXPECT_EQ(exit->exit_code, 2) << ReadAll(log);
    EXPECT_THAT(ReadAll(log), ::testing::HasSubstr(runs[k].message));
  }
}

}  // namespace
}  // namespace cartomatic
