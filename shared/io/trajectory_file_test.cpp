#include "shared/io/trajectory_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "shared/io/io_test_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::io::testing::ReadAll;
using ::cartomatic::io::testing::WriteBytes;
using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::StartsWith;

TEST(TrajectoryFileTest, RoundTripKeepsCarmenTimestampsAndExactPoses) {
  const std::vector<TrajectoryPose> poses = {
      {.timestamp = 1134864629.895182, .pose = Pose2(576.536523, 0.106594, -2.255213)},
      {.timestamp = 1134864630.105179, .pose = Pose2(0.1 + 0.2, -1e-7, 3.0)},
      {.timestamp = 32.9068, .pose = Pose2(0, 0, 0)},
  };
  const std::string path = ::cartomatic::testing::TempDir() + "/trajectory.txt";
  ASSERT_THAT(WriteTrajectory(path, poses), IsOk());
  const std::string text = ReadAll(path);
  EXPECT_THAT(text, StartsWith("# timestamp x y theta"));
  EXPECT_THAT(text, HasSubstr("\n1134864629.895182 576.536523 0.106594 -2.255213\n"));
  EXPECT_THAT(text, HasSubstr("\n32.906800 0 0 0\n"));  // Always 6 decimals.

  const Result<std::vector<TrajectoryPose>> read = ReadTrajectory(path);
  ASSERT_THAT(read, IsOk());
  ASSERT_EQ(read->size(), poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    EXPECT_DOUBLE_EQ((*read)[k].timestamp, poses[k].timestamp);
    // Exact: the shortest round-trip text.
    EXPECT_EQ((*read)[k].pose.x(), poses[k].pose.x());
    EXPECT_EQ((*read)[k].pose.y(), poses[k].pose.y());
    EXPECT_EQ((*read)[k].pose.theta(), poses[k].pose.theta());
  }
}

TEST(TrajectoryFileTest, ParsesCommentsBlankLinesTabsAndCrLf) {
  const Result<std::vector<TrajectoryPose>> read = ParseTrajectory(
      "# written by hand\n"
      "\n"
      "  10.5\t1 2 0.5   # trailing comment\r\n"
      "11.5 -1 -2 7.0\n"
      "   \n"
      "12 0 0 0",  // No final newline.
      "t.txt");
  ASSERT_THAT(read, IsOk());
  ASSERT_EQ(read->size(), 3u);
  EXPECT_DOUBLE_EQ((*read)[0].timestamp, 10.5);
  EXPECT_THAT((*read)[0].pose, IsNearly(Pose2(1, 2, 0.5), 1e-15));
  EXPECT_THAT((*read)[1].pose, IsNearly(Pose2(-1, -2, 7.0 - 2 * std::numbers::pi), 1e-12));
  EXPECT_DOUBLE_EQ((*read)[2].timestamp, 12.0);
  EXPECT_THAT(*ParseTrajectory("", "t.txt"), IsEmpty());
  EXPECT_THAT(*ParseTrajectory("# only a comment\n", "t.txt"), IsEmpty());
}

TEST(TrajectoryFileTest, ErrorsNameFileLineAndField) {
  EXPECT_THAT(
      ParseTrajectory("1 2 3 4\n\n5 6 7\n", "t.txt"),
      StatusIs(StatusCode::kDataLoss,
               AllOf(HasSubstr("t.txt:3:"), HasSubstr("expected 4 fields"), HasSubstr("got 3"))));
  EXPECT_THAT(ParseTrajectory("1 2 3 4 5\n", "t.txt"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("got 5")));
  EXPECT_THAT(ParseTrajectory("1 2 3 4\n2 2 abc 4\n", "t.txt"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("t.txt:2:"), HasSubstr("field 'y'"),
                                                    HasSubstr("not a number: 'abc'"))));
  EXPECT_THAT(ParseTrajectory("1.5s 2 3 4\n", "t.txt"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("field 'timestamp'")));
  EXPECT_THAT(
      ParseTrajectory("1 2 3 nan\n", "t.txt"),
      StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("field 'theta'"), HasSubstr("not finite"))));
  EXPECT_THAT(ReadTrajectory(::cartomatic::testing::TempDir() + "/missing.txt"),
              StatusIs(StatusCode::kNotFound, HasSubstr("missing.txt")));
}

TEST(TrajectoryFileTest, WriterRejectsNonFiniteValuesAndMissingFolders) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<TrajectoryPose> bad = {{.timestamp = 1.0, .pose = Pose2()},
                                           {.timestamp = 2.0, .pose = Pose2(nan, 0, 0)}};
  const std::string dir = ::cartomatic::testing::TempDir();
  EXPECT_THAT(WriteTrajectory(dir + "/bad.txt", bad),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("bad.txt"), HasSubstr("pose 1"), HasSubstr("x"))));
  const std::vector<TrajectoryPose> bad_time = {
      {.timestamp = std::numeric_limits<double>::infinity(), .pose = Pose2()}};
  EXPECT_THAT(FormatTrajectory(bad_time),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("timestamp")));
  EXPECT_THAT(WriteTrajectory(dir + "/no/such/folder/t.txt", {}),
              StatusIs(StatusCode::kNotFound, HasSubstr("does not exist")));
  // An empty trajectory is a valid file (header only).
  ASSERT_THAT(WriteTrajectory(dir + "/empty.txt", {}), IsOk());
  EXPECT_THAT(*ReadTrajectory(dir + "/empty.txt"), IsEmpty());
  WriteBytes(dir + "/big.txt", "1e300 0 0 0\n");
  const Result<std::vector<TrajectoryPose>> big = ReadTrajectory(dir + "/big.txt");
  ASSERT_THAT(big, IsOk());
  EXPECT_THAT(FormatTrajectory(*big), IsOk());  // No fixed-width overflow.
}

}  // namespace
}  // namespace cartomatic::io
