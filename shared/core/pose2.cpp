#include "shared/core/pose2.h"

#include <cstdio>

namespace cartomatic {

std::string Pose2::DebugString() const {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "{x: %.4f, y: %.4f, theta: %.4f}", x(), y(), theta_);
  return buf;
}

}  // namespace cartomatic
