#include "shared/process/process_group.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "shared/process/shutdown_signal.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::process {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

// Generous limits: they only bound a failure, a passing run takes milliseconds.
constexpr Duration kExitTimeout = std::chrono::seconds(10);
constexpr auto kDeathDeadline = std::chrono::seconds(2);

// The test binary re-executes itself with this variable set to act as an intermediate
// supervisor: it spawns `sleep 100`, prints the sleeper's pid and waits to be killed.
constexpr char kRoleVariable[] = "CARTOMATIC_PROCESS_TEST_ROLE";

int RunIntermediateSupervisor() {
  ProcessGroup group;
  const Result<pid_t> sleeper = group.Spawn({.name = "sleeper", .argv = {"sleep", "100"}});
  if (!sleeper.ok()) {
    std::printf("error %s\n", sleeper.status().ToString().c_str());
    return 1;
  }
  std::printf("sleeper %d\n", static_cast<int>(*sleeper));
  std::fflush(stdout);
  while (true) ::pause();  // Until the test kills this process with SIGKILL.
}

// Before main(). In the intermediate supervisor, gtest never runs. In the test process,
// orphans of its descendants (a grandchild whose parent died) come to it rather than to
// init, so it can check that they died and reap them: a container's init may not.
[[maybe_unused]] const bool kProcessSetUp = [] {
  const char* role = std::getenv(kRoleVariable);
  if (role != nullptr && std::strcmp(role, "supervisor") == 0) ::_exit(RunIntermediateSupervisor());
  return ::prctl(PR_SET_CHILD_SUBREAPER, 1) == 0;
}();

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Polls `path` until it contains `text`; the file's contents at the end.
std::string WaitForFileContaining(const std::string& path, const std::string& text) {
  const auto deadline = Clock::now() + kExitTimeout;
  std::string contents = ReadAll(path);
  while (contents.find(text) == std::string::npos && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    contents = ReadAll(path);
  }
  return contents;
}

// True when `pid` no longer runs: gone, or a zombie waiting for a parent that is not
// ours (a container's init may never reap it).
bool HasEnded(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return true;
  const size_t paren = stat.rfind(')');
  if (paren == std::string::npos || paren + 2 >= stat.size()) return true;
  const char state = stat[paren + 2];
  return state == 'Z' || state == 'X';
}

// Waits until an orphaned descendant `pid` has died and, being a subreaper, reaps it.
bool DiesWithin(pid_t pid, std::chrono::milliseconds limit) {
  const auto deadline = Clock::now() + limit;
  while (true) {
    const pid_t reaped = ::waitpid(pid, nullptr, WNOHANG);
    if (reaped == pid || (reaped < 0 && HasEnded(pid))) return true;
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// The process is reaped (by us): not our child any more.
bool IsReaped(pid_t pid) { return ::waitpid(pid, nullptr, WNOHANG) < 0 && errno == ECHILD; }

ChildExit SpawnAndWait(const ChildSpec& spec) {
  ProcessGroup group;
  const Result<pid_t> pid = group.Spawn(spec);
  EXPECT_THAT(pid, IsOk());
  const std::optional<ChildExit> exit = group.WaitAny(kExitTimeout);
  EXPECT_TRUE(exit.has_value()) << spec.name << " did not exit";
  EXPECT_EQ(group.size(), 0u);
  return exit.value_or(ChildExit{});
}

TEST(ProcessGroupTest, ReportsExitCodes) {
  const ChildExit ok = SpawnAndWait({.name = "true", .argv = {"/bin/true"}});
  EXPECT_EQ(ok.name, "true");
  EXPECT_EQ(ok.kind, ChildExit::Kind::kExited);
  EXPECT_EQ(ok.exit_code, 0);
  EXPECT_TRUE(ok.clean());
  EXPECT_THAT(ok.ToString(), HasSubstr("exited with code 0"));

  const ChildExit failed = SpawnAndWait({.name = "false", .argv = {"/bin/false"}});
  EXPECT_EQ(failed.kind, ChildExit::Kind::kExited);
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_FALSE(failed.clean());

  const ChildExit code = SpawnAndWait({.name = "sh", .argv = {"/bin/sh", "-c", "exit 42"}});
  EXPECT_EQ(code.exit_code, 42);
}

TEST(ProcessGroupTest, TellsACrashFromACleanExit) {
  const ChildExit crash =
      SpawnAndWait({.name = "robot_1", .argv = {"/bin/sh", "-c", "kill -9 $$"}});
  EXPECT_EQ(crash.kind, ChildExit::Kind::kSignaled);
  EXPECT_EQ(crash.signal_number, SIGKILL);
  EXPECT_FALSE(crash.signaled_by_supervisor);
  EXPECT_FALSE(crash.clean());
  EXPECT_THAT(crash.ToString(), HasSubstr("robot_1"));
  EXPECT_THAT(crash.ToString(), HasSubstr("killed by SIGKILL"));
}

TEST(ProcessGroupTest, FindsProgramsInPath) {
  const ChildExit exit = SpawnAndWait({.name = "true", .argv = {"true"}});
  EXPECT_TRUE(exit.clean());
}

TEST(ProcessGroupTest, KillOneOfSeveral) {
  ProcessGroup group;
  const Result<pid_t> robot1 = group.Spawn({.name = "robot_1", .argv = {"sleep", "100"}});
  const Result<pid_t> robot2 = group.Spawn({.name = "robot_2", .argv = {"sleep", "100"}});
  ASSERT_THAT(robot1, IsOk());
  ASSERT_THAT(robot2, IsOk());
  EXPECT_EQ(group.size(), 2u);
  EXPECT_TRUE(group.Contains("robot_2"));

  ASSERT_THAT(group.Kill("robot_2", SIGKILL), IsOk());
  const std::optional<ChildExit> exit = group.WaitAny(kExitTimeout);
  ASSERT_TRUE(exit.has_value());
  EXPECT_EQ(exit->name, "robot_2");
  EXPECT_EQ(exit->pid, *robot2);
  EXPECT_EQ(exit->kind, ChildExit::Kind::kSignaled);
  EXPECT_EQ(exit->signal_number, SIGKILL);
  EXPECT_TRUE(exit->signaled_by_supervisor);
  EXPECT_TRUE(IsReaped(*robot2));
  EXPECT_FALSE(group.Contains("robot_2"));
  EXPECT_EQ(group.size(), 1u);
  EXPECT_FALSE(group.Poll().has_value());  // robot_1 still runs.

  EXPECT_THAT(group.Kill("robot_2", SIGTERM),
              StatusIs(StatusCode::kNotFound, HasSubstr("robot_2")));
  EXPECT_THAT(group.Kill(*robot1, SIGTERM), IsOk());
  const std::optional<ChildExit> second = group.WaitAny(kExitTimeout);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->name, "robot_1");
  EXPECT_EQ(second->signal_number, SIGTERM);
}

TEST(ProcessGroupTest, WaitAnyTimesOutWhileChildrenRun) {
  ProcessGroup group;
  EXPECT_FALSE(group.WaitAny(kExitTimeout).has_value());  // Nothing to wait for: at once.
  ASSERT_THAT(group.Spawn({.name = "sleep", .argv = {"sleep", "100"}}), IsOk());
  const auto start = Clock::now();
  EXPECT_FALSE(group.WaitAny(std::chrono::milliseconds(50)).has_value());
  EXPECT_GE(Clock::now() - start, std::chrono::milliseconds(50));
  EXPECT_EQ(group.size(), 1u);
}

TEST(ProcessGroupTest, WaitAnyReturnsEarlyOnShutdown) {
  ProcessGroup group;
  ASSERT_THAT(group.Spawn({.name = "sleep", .argv = {"sleep", "100"}}), IsOk());
  ShutdownSignal shutdown;
  std::thread requester([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    shutdown.Request();
  });
  const auto start = Clock::now();
  EXPECT_FALSE(group.WaitAny(std::chrono::seconds(60), &shutdown).has_value());
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(30));
  requester.join();
  EXPECT_EQ(group.size(), 1u);
}

TEST(ProcessGroupTest, StopAllTerminatesWithinGrace) {
  ProcessGroup group;
  const Result<pid_t> a = group.Spawn({.name = "a", .argv = {"sleep", "100"}});
  const Result<pid_t> b = group.Spawn({.name = "b", .argv = {"sleep", "100"}});
  ASSERT_THAT(a, IsOk());
  ASSERT_THAT(b, IsOk());
  const Duration grace = std::chrono::seconds(8);
  const auto start = Clock::now();
  const std::vector<ChildExit> exits = group.StopAll(grace);
  EXPECT_LT(Clock::now() - start, grace);
  ASSERT_EQ(exits.size(), 2u);
  for (const ChildExit& exit : exits) {
    EXPECT_EQ(exit.kind, ChildExit::Kind::kSignaled) << exit.ToString();
    EXPECT_EQ(exit.signal_number, SIGTERM) << exit.ToString();
    EXPECT_TRUE(exit.signaled_by_supervisor);
  }
  EXPECT_EQ(group.size(), 0u);
  EXPECT_TRUE(IsReaped(*a));
  EXPECT_TRUE(IsReaped(*b));
}

TEST(ProcessGroupTest, StopAllKillsWhatIgnoresSigtermAfterGrace) {
  const std::string log = ::cartomatic::testing::TempDir() + "/stubborn.log";
  ProcessGroup group;
  // The shell and its background sleep both ignore SIGTERM; "ready" says the trap is set.
  const Result<pid_t> pid =
      group.Spawn({.name = "stubborn",
                   .argv = {"/bin/sh", "-c", "trap '' TERM; sleep 100 & echo \"ready $!\"; wait"},
                   .log_path = log});
  ASSERT_THAT(pid, IsOk());
  const std::string ready = WaitForFileContaining(log, "\n");
  pid_t grandchild = 0;
  ASSERT_EQ(std::sscanf(ready.c_str(), "ready %d", &grandchild), 1) << ready;

  const Duration grace = std::chrono::milliseconds(300);
  const auto start = Clock::now();
  const std::vector<ChildExit> exits = group.StopAll(grace);
  EXPECT_GE(Clock::now() - start, grace);
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(8));
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].kind, ChildExit::Kind::kSignaled);
  EXPECT_EQ(exits[0].signal_number, SIGKILL);
  EXPECT_TRUE(IsReaped(*pid));
  // The shell's own child was in its process group: no orphan left behind.
  EXPECT_TRUE(DiesWithin(grandchild, kDeathDeadline));
}

TEST(ProcessGroupTest, ReportingAnExitSweepsTheChildsGroup) {
  const std::string log = ::cartomatic::testing::TempDir() + "/leaver.log";
  ProcessGroup group;
  // The shell exits at once, leaving a background sleep in its group.
  ASSERT_THAT(group.Spawn({.name = "leaver",
                           .argv = {"/bin/sh", "-c", "sleep 100 & echo \"ready $!\""},
                           .log_path = log}),
              IsOk());
  const std::optional<ChildExit> exit = group.WaitAny(kExitTimeout);
  ASSERT_TRUE(exit.has_value());
  EXPECT_TRUE(exit->clean()) << exit->ToString();
  pid_t grandchild = 0;
  ASSERT_EQ(std::sscanf(ReadAll(log).c_str(), "ready %d", &grandchild), 1);
  EXPECT_TRUE(DiesWithin(grandchild, kDeathDeadline));
}

TEST(ProcessGroupTest, DestructorStopsAndReaps) {
  pid_t pid = 0;
  {
    ProcessGroup group({.destructor_grace = std::chrono::seconds(5)});
    const Result<pid_t> spawned = group.Spawn({.name = "sleep", .argv = {"sleep", "100"}});
    ASSERT_THAT(spawned, IsOk());
    pid = *spawned;
  }
  EXPECT_TRUE(IsReaped(pid));
  EXPECT_TRUE(HasEnded(pid));
}

TEST(ProcessGroupTest, SpawnErrors) {
  ProcessGroup group;
  EXPECT_THAT(group.Spawn({.name = "ghost", .argv = {"/no/such/binary"}}),
              StatusIs(StatusCode::kNotFound, HasSubstr("/no/such/binary")));
  EXPECT_THAT(group.Spawn({.name = "ghost", .argv = {"cartomatic-no-such-program"}}),
              StatusIs(StatusCode::kNotFound, HasSubstr("cartomatic-no-such-program")));
  EXPECT_THAT(group.Spawn({.name = "folder", .argv = {"/tmp"}}),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("/tmp")));
  EXPECT_THAT(group.Spawn({.name = "", .argv = {"/bin/true"}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("name")));
  EXPECT_THAT(group.Spawn({.name = "empty", .argv = {}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("argv")));
  EXPECT_THAT(group.Spawn({.name = "env", .argv = {"/bin/true"}, .env = {{"A=B", "c"}}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("A=B")));
  EXPECT_THAT(group.Spawn({.name = "log", .argv = {"/bin/true"}, .log_path = "/no/such/dir/x.log"}),
              StatusIs(StatusCode::kNotFound, HasSubstr("/no/such/dir/x.log")));
  EXPECT_EQ(group.size(), 0u);  // Nothing started, nothing left to reap.

  ASSERT_THAT(group.Spawn({.name = "sim", .argv = {"sleep", "100"}}), IsOk());
  EXPECT_THAT(group.Spawn({.name = "sim", .argv = {"sleep", "100"}}),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("sim")));
  EXPECT_EQ(group.size(), 1u);
}

TEST(ProcessGroupTest, LogsAndEnvironment) {
  const std::string log = ::cartomatic::testing::TempDir() + "/child.log";
  ::setenv("CARTOMATIC_TEST_REPLACED", "old", 1);
  const ChildExit exit = SpawnAndWait(
      {.name = "talker",
       .argv = {"/bin/sh", "-c",
                "echo out; echo err >&2; echo \"added=$CARTOMATIC_TEST_ADDED\"; "
                "env | grep '^CARTOMATIC_TEST_REPLACED='; read line; echo \"stdin=$?\""},
       .env = {{"CARTOMATIC_TEST_ADDED", "hello world"}, {"CARTOMATIC_TEST_REPLACED", "new"}},
       .log_path = log});
  ::unsetenv("CARTOMATIC_TEST_REPLACED");
  EXPECT_TRUE(exit.clean()) << exit.ToString();
  // stdin is /dev/null: `read` meets end of file at once instead of blocking.
  EXPECT_EQ(ReadAll(log), "out\nerr\nadded=hello world\nCARTOMATIC_TEST_REPLACED=new\nstdin=1\n");

  // A second run truncates the log.
  SpawnAndWait({.name = "again", .argv = {"/bin/echo", "second"}, .log_path = log});
  EXPECT_EQ(ReadAll(log), "second\n");
}

TEST(ProcessGroupTest, ChildStartsWithDefaultSignalsAndNoLeakedDescriptors) {
  // The supervisor ignores SIGTERM and blocks SIGINT; the child must not inherit either.
  struct sigaction ignore = {};
  struct sigaction previous = {};
  ignore.sa_handler = SIG_IGN;
  ASSERT_EQ(::sigaction(SIGTERM, &ignore, &previous), 0);
  sigset_t block;
  sigset_t previous_mask;
  ::sigemptyset(&block);
  ::sigaddset(&block, SIGINT);
  ASSERT_EQ(::pthread_sigmask(SIG_BLOCK, &block, &previous_mask), 0);
  // A descriptor opened without O_CLOEXEC (as some libraries do).
  const int opened = ::open("/dev/null", O_RDONLY);
  const int leaky = ::fcntl(opened, F_DUPFD, 100);
  ::close(opened);
  ASSERT_GE(leaky, 100);

  const std::string log = ::cartomatic::testing::TempDir() + "/signals.log";
  ProcessGroup group;
  const Result<pid_t> pid = group.Spawn(
      {.name = "probe",
       .argv = {"/bin/sh", "-c",
                "grep -E '^(SigIgn|SigBlk):' /proc/self/status; "
                "[ -e /proc/self/fd/" +
                    std::to_string(leaky) + " ] && echo leaked || echo closed; sleep 100"},
       .log_path = log});
  ::sigaction(SIGTERM, &previous, nullptr);
  ::pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);
  ASSERT_THAT(pid, IsOk());
  const std::string probe = WaitForFileContaining(log, "\nclosed\n");
  EXPECT_THAT(probe, HasSubstr("closed"));
  EXPECT_THAT(probe, HasSubstr("SigBlk:\t0000000000000000"));
  EXPECT_THAT(probe, HasSubstr("SigIgn:\t0000000000000000"));

  ASSERT_THAT(group.Kill("probe", SIGTERM), IsOk());
  const std::optional<ChildExit> exit = group.WaitAny(kExitTimeout);
  ASSERT_TRUE(exit.has_value());
  EXPECT_EQ(exit->signal_number, SIGTERM);
  ::close(leaky);
}

// kill -9 of the supervisor: its children die with it (PR_SET_PDEATHSIG).
TEST(ProcessGroupTest, ChildrenDieWithAKilledSupervisor) {
  const std::string log = ::cartomatic::testing::TempDir() + "/supervisor.log";
  ProcessGroup group;
  const Result<pid_t> supervisor = group.Spawn({.name = "supervisor",
                                                .argv = {"/proc/self/exe"},
                                                .env = {{kRoleVariable, "supervisor"}},
                                                .log_path = log});
  ASSERT_THAT(supervisor, IsOk());
  const std::string line = WaitForFileContaining(log, "\n");
  pid_t sleeper = 0;
  ASSERT_EQ(std::sscanf(line.c_str(), "sleeper %d", &sleeper), 1) << line;
  ASSERT_FALSE(HasEnded(sleeper));

  ASSERT_THAT(group.Kill("supervisor", SIGKILL), IsOk());
  const std::optional<ChildExit> exit = group.WaitAny(kExitTimeout);
  ASSERT_TRUE(exit.has_value());
  EXPECT_EQ(exit->signal_number, SIGKILL);
  EXPECT_TRUE(DiesWithin(sleeper, kDeathDeadline)) << "sleep " << sleeper << " outlived it";
}

}  // namespace
}  // namespace cartomatic::process
