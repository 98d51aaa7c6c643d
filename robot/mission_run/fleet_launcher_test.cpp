// The mission's processes with stand-in programs (shell scripts named like
// the real ones in a temporary bin folder): what each is started with, a
// test kill, a station that fails at startup, and the stop at the end.
#include "robot/mission_run/fleet_launcher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <thread>

#include "shared/io/file_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::mission_run {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

void WriteProgram(const std::string& path, const std::string& script) {
  ASSERT_THAT(io::WriteFileAtomically(path, "#!/bin/sh\n" + script), IsOk());
  ASSERT_EQ(chmod(path.c_str(), 0755), 0);
}

// Waits up to 5 s for `path` to contain `text`; returns the file.
std::string WaitForLog(const std::string& path, const std::string& text) {
  std::string log;
  for (int i = 0; i < 500; ++i) {
    Result<std::string> t = io::ReadFileToString(path);
    if (t.ok() && t->find(text) != std::string::npos) return *t;
    if (t.ok()) log = *t;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return log;
}

class FleetLauncherTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cartomatic::testing::TempDir();
    std::filesystem::create_directories(dir_ + "/logs");
    // The simulator runs until killed; a node stops cleanly on SIGTERM; the
    // station cannot bind.
    WriteProgram(dir_ + "/cartomatic-sim",
                 "echo \"sim $* domain=$CARTOMATIC_DDS_DOMAIN\"\nexec sleep 30\n");
    WriteProgram(dir_ + "/minirex-node",
                 "echo \"node $*\"\ntrap 'echo stopping; exit 0' TERM\n"
                 "while :; do sleep 0.05; done\n");
    WriteProgram(dir_ + "/gcs-server",
                 "echo \"gcs $*\"\necho 'cannot bind the port' >&2\nexit 3\n");
  }

  FleetLaunchOptions Options() const {
    FleetLaunchOptions o;
    o.bin_dir = dir_;
    o.out_dir = dir_;
    o.domain = 7;
    o.scenario_file = dir_ + "/scenario.json";
    o.starts = {Pose2(1.0, 2.0, 0.0), Pose2(1.5, 2.0, 0.25)};
    o.node_config = dir_ + "/node.json";
    o.sim_duration = std::chrono::seconds(2100);
    o.station_port = 4242;
    return o;
  }

  std::string dir_;
};

TEST_F(FleetLauncherTest, StartsTheSimulatorAndOneNodePerRobotWithTheirFlags) {
  FleetLauncher launcher(Options());
  ASSERT_THAT(launcher.StartFleet(), IsOk());
  const std::vector<const ChildRecord*> children = launcher.children();
  ASSERT_EQ(children.size(), 3u);
  EXPECT_EQ(children[0]->name, "sim");
  EXPECT_EQ(children[0]->role, ChildRecord::Role::kSimulator);
  EXPECT_EQ(children[2]->name, "robot_1");
  EXPECT_EQ(children[2]->robot, 1);
  EXPECT_EQ(&launcher.robot(1), children[2]);
  for (const ChildRecord* c : children) EXPECT_GT(c->pid, 0);

  const std::string sim = "sim run --scenario " + dir_ + "/scenario.json --domain 7 --stats " +
                          dir_ + "/sim_stats.json --duration 2100.000000 --lockstep-timeout 10 " +
                          "--mission-holds domain=7";
  EXPECT_THAT(WaitForLog(dir_ + "/logs/sim.log", "domain="), HasSubstr(sim));
  const std::string node = "node --robot 1 --start 1.5,2,0.25 --domain 7 --max-robots 2 --out " +
                           dir_ + " --config " + dir_ + "/node.json";
  EXPECT_THAT(WaitForLog(dir_ + "/logs/robot_1.log", "--config"), HasSubstr(node));
  launcher.StopAll(std::chrono::seconds(5));
}

// Issue 17 §5: the simulator and each node behind their host's wrapper (as
// `ip netns exec NS` in tests/hosts_netns_test.sh), "{robot}" replaced.
TEST_F(FleetLauncherTest, HostWrappersGoBeforeTheCommandLines) {
  WriteProgram(dir_ + "/on-host", "echo \"on host $1\"\nshift\nexec \"$@\"\n");
  FleetLaunchOptions o = Options();
  o.sim_wrapper = {dir_ + "/on-host", "simhost"};
  o.robot_wrapper = {dir_ + "/on-host", "robot{robot}-host"};
  FleetLauncher launcher(o);
  ASSERT_THAT(launcher.StartFleet(), IsOk());
  EXPECT_THAT(WaitForLog(dir_ + "/logs/sim.log", "domain="),
              HasSubstr("on host simhost\nsim run --scenario"));
  EXPECT_THAT(WaitForLog(dir_ + "/logs/robot_1.log", "--config"),
              HasSubstr("on host robot1-host\nnode --robot 1 --start 1.5,2,0.25"));
  EXPECT_THAT(WaitForLog(dir_ + "/logs/robot_0.log", "--config"),
              HasSubstr("on host robot0-host\nnode --robot 0"));
  // The wrapper execs: the recorded pid is the node's, so a stop reaches it.
  launcher.StopAll(std::chrono::seconds(5));
  EXPECT_THAT(WaitForLog(dir_ + "/logs/robot_1.log", "stopping"), HasSubstr("stopping"));
}

TEST_F(FleetLauncherTest, ATestKillIsRecordedAndTheStopEndsEveryone) {
  FleetLauncher launcher(Options());
  ASSERT_THAT(launcher.StartFleet(), IsOk());
  WaitForLog(dir_ + "/logs/robot_0.log", "node");  // Its SIGTERM trap is set.
  ASSERT_THAT(launcher.KillRobot(1), IsOk());
  const ChildRecord* exited = nullptr;
  for (int i = 0; i < 500 && exited == nullptr; ++i) {
    exited = launcher.PollExit(/*during_mission=*/true);
    if (exited == nullptr) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_NE(exited, nullptr);
  EXPECT_EQ(exited->name, "robot_1");
  EXPECT_TRUE(exited->killed_by_test);
  EXPECT_TRUE(exited->exited_during_mission);
  ASSERT_TRUE(exited->exit.has_value());
  EXPECT_EQ(exited->exit->kind, process::ChildExit::Kind::kSignaled);
  EXPECT_EQ(exited->exit->signal_number, SIGKILL);
  EXPECT_TRUE(exited->cpu_seconds.has_value());   // Sampled just before the kill.
  ASSERT_TRUE(exited->peak_rss_mib.has_value());  // Issue 17 §4: memory per node.
  EXPECT_GT(*exited->peak_rss_mib, 0.0);          // Kilobytes when sampled between fork and exec.
  EXPECT_THAT(launcher.KillRobot(5), StatusIs(StatusCode::kNotFound, HasSubstr("robot 5")));

  launcher.StopAll(std::chrono::seconds(5));
  const ChildRecord& node = launcher.robot(0);
  ASSERT_TRUE(node.exit.has_value());
  EXPECT_TRUE(node.exit->clean()) << node.exit->ToString();
  EXPECT_FALSE(node.exited_during_mission);
  const ChildRecord& sim = *launcher.children()[0];
  ASSERT_TRUE(sim.exit.has_value());
  EXPECT_EQ(sim.exit->signal_number, SIGTERM);
  EXPECT_TRUE(sim.exit->signaled_by_supervisor);
}

TEST_F(FleetLauncherTest, AStationThatExitsAtStartupIsAnErrorQuotingItsLog) {
  FleetLauncher launcher(Options());
  const Result<gcs_client::StationAddress> station = launcher.StartStation();
  EXPECT_THAT(station, StatusIs(StatusCode::kUnavailable, HasSubstr("exited at startup")));
  EXPECT_THAT(station.status().message(), HasSubstr("cannot bind the port"));
  ASSERT_TRUE(launcher.has_station());
  const ChildRecord& gcs = *launcher.children().back();
  EXPECT_EQ(gcs.role, ChildRecord::Role::kStation);
  ASSERT_TRUE(gcs.exit.has_value());
  EXPECT_EQ(gcs.exit->exit_code, 3);
  EXPECT_THAT(WaitForLog(dir_ + "/logs/gcs.log", "gcs"),
              HasSubstr("gcs --data-dir " + dir_ +
                        "/gcs --bind 127.0.0.1 --port 4242 --domain 7 "
                        "--reference-area 0.000"));
}

TEST_F(FleetLauncherTest, PassesEachAllowedOriginToTheStation) {
  FleetLaunchOptions options = Options();
  options.station_allow_origins = {"https://app.foxglove.dev", "http://viewer.local:8000"};
  FleetLauncher launcher(options);
  EXPECT_FALSE(launcher.StartStation().ok());  // The stand-in station exits at once.
  EXPECT_THAT(WaitForLog(dir_ + "/logs/gcs.log", "gcs"),
              HasSubstr("--reference-area 0.000 --allow-origin https://app.foxglove.dev "
                        "--allow-origin http://viewer.local:8000"));
}

TEST(LogTail, QuotesTheLastLines) {
  const std::string dir = cartomatic::testing::TempDir();
  ASSERT_THAT(io::WriteFileAtomically(dir + "/a.log", "one\ntwo\nthree\n\n"), IsOk());
  EXPECT_EQ(LogTail(dir + "/a.log", 2), "two\nthree");
  EXPECT_EQ(LogTail(dir + "/a.log", 10), "one\ntwo\nthree");
  EXPECT_EQ(LogTail(dir + "/missing.log", 2), "");
}

}  // namespace
}  // namespace cartomatic::mission_run
