// Lost-writer detection: a node learns within ~2 s (the RobotState liveliness
// lease) that another robot's RobotState writer is gone, whether its
// participant was deleted or its process was killed with SIGKILL.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>

#include "shared/dds/dds_loop.h"
#include "shared/dds/dds_test_util.h"
#include "shared/testing/matchers.h"

extern char** environ;

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsOk;
using testing::TestDomainId;
using testing::WaitUntil;

// What a node's DDS thread sees of the RobotState topic.
class FleetWatcher {
 public:
  explicit FleetWatcher(const Participant& participant) {
    auto topic = Topic<cartomatic_msgs_RobotState>::Create(participant);
    EXPECT_THAT(topic, IsOk());
    topic_.emplace(std::move(topic).value());
    auto reader = Reader<cartomatic_msgs_RobotState>::Create(participant, *topic_);
    EXPECT_THAT(reader, IsOk());
    reader_.emplace(std::move(reader).value());
    auto loop = DdsLoop::Create(participant, nullptr);
    EXPECT_THAT(loop, IsOk());
    loop_ = std::move(loop).value();
    EXPECT_THAT(loop_->Subscribe(
                    &*reader_,
                    [this](RobotStatus status) {
                      std::lock_guard<std::mutex> lock(mu_);
                      last_alive_robot_ = status.robot;
                    },
                    [this](const InstanceChange& change) {
                      std::lock_guard<std::mutex> lock(mu_);
                      gone_robot_ = change.robot_id;
                      gone_state_ = change.state;
                    }),
                IsOk());
    EXPECT_THAT(loop_->WatchStatus(&*reader_, {},
                                   [this](const LivelinessChanged& change) {
                                     alive_writers_ = static_cast<int>(change.alive_count);
                                   }),
                IsOk());
    loop_->Start();
  }
  ~FleetWatcher() { loop_->Stop(); }

  std::optional<int> last_alive_robot() {
    std::lock_guard<std::mutex> lock(mu_);
    return last_alive_robot_;
  }
  std::optional<int> gone_robot() {
    std::lock_guard<std::mutex> lock(mu_);
    return gone_robot_;
  }
  std::optional<InstanceState> gone_state() {
    std::lock_guard<std::mutex> lock(mu_);
    return gone_state_;
  }
  int alive_writers() const { return alive_writers_.load(); }

 private:
  std::optional<Topic<cartomatic_msgs_RobotState>> topic_;
  std::optional<Reader<cartomatic_msgs_RobotState>> reader_;
  std::unique_ptr<DdsLoop> loop_;
  std::mutex mu_;
  std::optional<int> last_alive_robot_;  // Guarded by mu_.
  std::optional<int> gone_robot_;        // Guarded by mu_.
  std::optional<InstanceState> gone_state_;
  std::atomic<int> alive_writers_{-1};
};

TEST(Liveliness, DeletedWriterParticipantIsNoticed) {
  auto watcher_side = Participant::Create(TestDomainId());
  ASSERT_THAT(watcher_side, IsOk());
  FleetWatcher watcher(*watcher_side);
  {
    auto robot = Participant::Create(TestDomainId());
    ASSERT_THAT(robot, IsOk());
    auto topic = Topic<cartomatic_msgs_RobotState>::Create(*robot);
    ASSERT_THAT(topic, IsOk());
    auto writer = Writer<cartomatic_msgs_RobotState>::Create(*robot, *topic);
    ASSERT_THAT(writer, IsOk());
    RobotStatus status;
    status.robot = 5;
    ASSERT_THAT(writer->Write(ToMessage(status)), IsOk());
    ASSERT_TRUE(WaitUntil([&] { return watcher.last_alive_robot() == 5; }));
  }  // Participant deleted.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(WaitUntil([&] { return watcher.gone_robot() == 5; }, std::chrono::seconds(3)));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  EXPECT_NE(watcher.gone_state(), InstanceState::kAlive);
}

TEST(Liveliness, KilledWriterProcessIsNoticedWithinThreeSeconds) {
  auto watcher_side = Participant::Create(TestDomainId());
  ASSERT_THAT(watcher_side, IsOk());
  FleetWatcher watcher(*watcher_side);

  const std::string domain = std::to_string(TestDomainId());
  char* argv[] = {const_cast<char*>(CARTOMATIC_DDS_TEST_PEER), const_cast<char*>(domain.c_str()),
                  const_cast<char*>("7"), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, CARTOMATIC_DDS_TEST_PEER, nullptr, nullptr, argv, environ), 0);
  const bool seen =
      WaitUntil([&] { return watcher.last_alive_robot() == 7; }, std::chrono::seconds(10));
  if (!seen) kill(pid, SIGKILL);
  ASSERT_TRUE(seen) << "no RobotState from the peer process";
  EXPECT_TRUE(WaitUntil([&] { return watcher.alive_writers() == 1; }));

  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(WaitUntil([&] { return watcher.gone_robot() == 7; }, std::chrono::seconds(3)));
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_LT(elapsed, std::chrono::seconds(3));
  EXPECT_EQ(watcher.gone_state(), InstanceState::kNoWriters);
  EXPECT_TRUE(WaitUntil([&] { return watcher.alive_writers() == 0; }, std::chrono::seconds(1)));
  std::printf("SIGKILLed writer noticed after %.2f s\n",
              std::chrono::duration<double>(elapsed).count());
}

}  // namespace
}  // namespace cartomatic::dds
