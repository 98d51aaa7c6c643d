// Domain matchers for tests (style guide §9).
#ifndef CARTOMATIC_SHARED_TESTING_MATCHERS_H_
#define CARTOMATIC_SHARED_TESTING_MATCHERS_H_

#include <gmock/gmock.h>

#include <cmath>

#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::testing {

// EXPECT_THAT(pose, IsNearly(expected, 1e-6)): translation within `tol` metres
// and rotation within `tol` radians (angle difference normalised).
MATCHER_P2(IsNearly, expected, tol,
           std::string("is within ") + ::testing::PrintToString(tol) + " of " +
               expected.DebugString()) {
  const double dt = (arg.translation() - expected.translation()).norm();
  const double dr = std::abs(NormalizeAngle(arg.theta() - expected.theta()));
  *result_listener << "pose " << arg.DebugString() << ", distance " << dt << " m, " << dr << " rad";
  return dt <= tol && dr <= tol;
}

// The status of a Status or of a Result<T>.
inline Status StatusOf(const Status& s) { return s; }
template <typename T>
Status StatusOf(const Result<T>& r) {
  return r.status();
}

MATCHER(IsOk, "is OK") {
  *result_listener << StatusOf(arg).ToString();
  return arg.ok();
}

// EXPECT_THAT(result, StatusIs(StatusCode::kDataLoss, HasSubstr("line 3")))
MATCHER_P2(StatusIs, code, message_matcher, "") {
  const Status s = StatusOf(arg);
  *result_listener << "status " << s.ToString();
  return s.code() == code &&
         ::testing::ExplainMatchResult(message_matcher, s.message(), result_listener);
}

}  // namespace cartomatic::testing

#endif  // CARTOMATIC_SHARED_TESTING_MATCHERS_H_
