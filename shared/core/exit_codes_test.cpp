#include "shared/core/exit_codes.h"

#include <gtest/gtest.h>

#include <csignal>

namespace cartomatic {
namespace {

TEST(ExitCodesTest, BadInputIsTwoAndEverythingElseOne) {
  // Issue 18: a bad map gave 1, 3 or 4 depending on how it was bad, and 3
  // collided with "completed but a node crashed".
  EXPECT_EQ(ExitCodeFor(InvalidArgumentError("x")), kExitBadInput);
  EXPECT_EQ(ExitCodeFor(NotFoundError("x")), kExitBadInput);
  EXPECT_EQ(ExitCodeFor(DataLossError("x")), kExitBadInput);
  EXPECT_EQ(ExitCodeFor(OutOfRangeError("x")), kExitBadInput);
  EXPECT_EQ(ExitCodeFor(UnavailableError("x")), kExitFailure);
  EXPECT_EQ(ExitCodeFor(InternalError("x")), kExitFailure);
  EXPECT_EQ(ExitCodeFor(FailedPreconditionError("x")), kExitFailure);
}

TEST(ExitCodesTest, MissionRows) {
  EXPECT_EQ(MissionExitCode(false, 0, false), 0);
  EXPECT_EQ(MissionExitCode(true, 0, true), 1);
  EXPECT_EQ(MissionExitCode(false, 0, true), 3);
  EXPECT_EQ(MissionExitCode(false, SIGINT, true), 130);
  EXPECT_EQ(MissionExitCode(false, SIGTERM, false), 143);
  // The codes are distinct: a script can tell every row apart.
  EXPECT_NE(kExitRobotCrashed, kExitBadInput);
  EXPECT_NE(kExitRobotCrashed, kExitFailure);
}

}  // namespace
}  // namespace cartomatic
