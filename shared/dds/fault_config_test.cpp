#include "shared/dds/fault_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "shared/dds/participant.h"

namespace cartomatic::dds {
namespace {

using ::testing::HasSubstr;

TEST(FaultConfigTest, LossIsPerMille) {
  Result<std::string> xml = LossyLoopbackXml(30.0);
  ASSERT_TRUE(xml.ok());
  EXPECT_THAT(*xml, HasSubstr("<XmitLossiness>300</XmitLossiness>"));
  EXPECT_THAT(*xml, HasSubstr("NetworkInterface name=\"lo\""));
  EXPECT_THAT(*xml, HasSubstr("<NackDelay>10 ms</NackDelay>"));
  EXPECT_THAT(LossyLoopbackXml(0.25).value(), HasSubstr("<XmitLossiness>3</XmitLossiness>"));
}

TEST(FaultConfigTest, OnBoardLinksLoseNothingAndRepairAsFast) {
  const std::string xml = OnBoardLoopbackXml();
  EXPECT_THAT(xml, HasSubstr("<XmitLossiness>0</XmitLossiness>"));
  EXPECT_THAT(xml, HasSubstr("<NackDelay>10 ms</NackDelay>"));
  EXPECT_THAT(xml, HasSubstr("NetworkInterface name=\"lo\""));
}

TEST(FaultConfigTest, RefusesOutOfRangeLoss) {
  for (double bad : {-1.0, 91.0, std::nan(""), 1e300}) {
    const Result<std::string> xml = LossyLoopbackXml(bad);
    ASSERT_FALSE(xml.ok()) << bad;
    EXPECT_THAT(xml.status().message(), HasSubstr("packet loss"));
  }
}

TEST(FaultConfigTest, CycloneAcceptsTheConfiguration) {
  // A participant on this helper's domain 82 (the config is per domain).
  const std::string path = ::testing::TempDir() + "/lossy_cyclonedds.xml";
  std::ofstream(path) << LossyLoopbackXml(10.0).value();
  ParticipantOptions options;
  options.config_file = path;
  Result<Participant> participant = Participant::Create(/*domain_id=*/82, options);
  EXPECT_TRUE(participant.ok()) << participant.status().ToString();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace cartomatic::dds
