#include "gcs_server/http/live_hub.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace cartomatic::gcs {
namespace {

class RecordingSink : public LiveSink {
 public:
  void DeliverFleet(std::shared_ptr<const std::string> text) override {
    got.push_back("fleet:" + *text);
  }
  void DeliverText(std::shared_ptr<const std::string> text) override {
    got.push_back("text:" + *text);
  }
  void DeliverTiles(int64_t mission, std::shared_ptr<const std::string> frame) override {
    got.push_back("tiles" + std::to_string(mission) + ":" + *frame);
  }
  std::vector<std::string> got;
};

TEST(LiveHubTest, DeliversInOrderToLiveSinksOnly) {
  LiveHub hub;
  auto a = std::make_shared<RecordingSink>();
  auto b = std::make_shared<RecordingSink>();
  hub.Add(a);
  hub.Add(b);
  hub.PublishFleet("f");
  hub.PublishText("e");
  hub.PublishTiles(3, "t");
  const std::vector<std::string> expected = {"fleet:f", "text:e", "tiles3:t"};
  EXPECT_EQ(a->got, expected);
  EXPECT_EQ(b->got, expected);
  EXPECT_EQ(hub.session_count(), 2u);
  b.reset();  // The hub holds no strong reference: the sink is gone.
  EXPECT_EQ(hub.session_count(), 1u);
  hub.PublishText("x");
  EXPECT_EQ(a->got.back(), "text:x");
}

TEST(LiveHubTest, ConcurrentPublishAndAdd) {
  LiveHub hub;
  std::vector<std::shared_ptr<RecordingSink>> keep;
  for (int i = 0; i < 4; ++i) {
    keep.push_back(std::make_shared<RecordingSink>());
    hub.Add(keep.back());
  }
  std::thread publisher([&] {
    for (int i = 0; i < 1000; ++i) hub.PublishFleet("f");
  });
  std::thread churn([&] {
    for (int i = 0; i < 1000; ++i) {
      auto temp = std::make_shared<RecordingSink>();
      hub.Add(temp);
    }
  });
  publisher.join();
  churn.join();
  EXPECT_EQ(hub.session_count(), 4u);
  for (const auto& sink : keep) EXPECT_EQ(sink->got.size(), 1000u);
}

}  // namespace
}  // namespace cartomatic::gcs
