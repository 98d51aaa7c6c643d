#include "shared/process/shutdown_signal.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

namespace cartomatic::process {
namespace {

using Clock = std::chrono::steady_clock;

// Waits that should end early are given this long; they only bound a failure.
constexpr Duration kLongWait = std::chrono::seconds(30);
constexpr auto kEarly = std::chrono::seconds(10);

TEST(ShutdownSignalTest, NotRequestedWaitsForTheTimeout) {
  ShutdownSignal shutdown;
  EXPECT_FALSE(shutdown.requested());
  EXPECT_EQ(shutdown.signal_number(), 0);
  const auto start = Clock::now();
  EXPECT_FALSE(shutdown.WaitFor(std::chrono::milliseconds(50)));
  EXPECT_GE(Clock::now() - start, std::chrono::milliseconds(50));
  EXPECT_FALSE(shutdown.WaitFor(Duration::zero()));
}

TEST(ShutdownSignalTest, SigtermRequestsShutdown) {
  ShutdownSignal shutdown;
  ASSERT_EQ(std::raise(SIGTERM), 0);
  EXPECT_TRUE(shutdown.requested());
  EXPECT_EQ(shutdown.signal_number(), SIGTERM);
  const auto start = Clock::now();
  EXPECT_TRUE(shutdown.WaitFor(kLongWait));
  EXPECT_LT(Clock::now() - start, kEarly);
}

TEST(ShutdownSignalTest, SignalFromAnotherThreadEndsAWait) {
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    ShutdownSignal shutdown;
    std::thread sender([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ::kill(::getpid(), signal_number);
    });
    const auto start = Clock::now();
    EXPECT_TRUE(shutdown.WaitFor(kLongWait)) << signal_number;
    EXPECT_LT(Clock::now() - start, kEarly);
    EXPECT_EQ(shutdown.signal_number(), signal_number);
    sender.join();
  }
}

TEST(ShutdownSignalTest, RequestEndsAWaitInAnotherThread) {
  ShutdownSignal shutdown;
  bool woke = false;
  std::thread waiter([&] { woke = shutdown.WaitFor(kLongWait); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto start = Clock::now();
  shutdown.Request();
  waiter.join();
  EXPECT_TRUE(woke);
  EXPECT_LT(Clock::now() - start, kEarly);
  EXPECT_TRUE(shutdown.requested());
  EXPECT_EQ(shutdown.signal_number(), 0);
  EXPECT_TRUE(shutdown.WaitFor(kLongWait));  // Stays requested.
}

TEST(ShutdownSignalTest, ANewInstanceStartsUnrequested) {
  {
    ShutdownSignal first;
    first.Request();
  }
  ShutdownSignal second;
  EXPECT_FALSE(second.requested());
  EXPECT_FALSE(second.WaitFor(std::chrono::milliseconds(1)));
}

void NoopHandler(int) {}

TEST(ShutdownSignalTest, DestructorRestoresPreviousHandlers) {
  struct sigaction mine = {};
  mine.sa_handler = NoopHandler;
  struct sigaction previous = {};
  ASSERT_EQ(::sigaction(SIGINT, &mine, &previous), 0);
  { ShutdownSignal shutdown; }
  struct sigaction now = {};
  ASSERT_EQ(::sigaction(SIGINT, &previous, &now), 0);
  EXPECT_EQ(now.sa_handler, &NoopHandler);
}

TEST(ShutdownSignalTest, KeepsIgnoringSighupUnderNohup) {
  std::signal(SIGHUP, SIG_IGN);
  {
    ShutdownSignal shutdown;
    ASSERT_EQ(std::raise(SIGHUP), 0);
    EXPECT_FALSE(shutdown.requested());
  }
  std::signal(SIGHUP, SIG_DFL);
}

TEST(ShutdownSignalDeathTest, SecondSignalTerminates) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        ShutdownSignal shutdown;
        std::raise(SIGINT);
        if (!shutdown.requested()) std::exit(1);
        std::raise(SIGINT);
        std::exit(0);  // Not reached.
      },
      ::testing::KilledBySignal(SIGINT), "");
}

TEST(ShutdownSignalDeathTest, OnlyOneInstance) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        ShutdownSignal a;
        ShutdownSignal b;
      },
      "only one ShutdownSignal");
}

}  // namespace
}  // namespace cartomatic::process
