// Numbers and points in operator-facing messages (events, refusals): two
// decimals, metres or radians as the caller says. One snprintf each: GCC 12's
// -Wrestrict misfires on "(" + std::string concatenations at -O3.
#ifndef CARTOMATIC_SHARED_CORE_TEXT_FORMAT_H_
#define CARTOMATIC_SHARED_CORE_TEXT_FORMAT_H_

#include <Eigen/Core>
#include <cstdio>
#include <string>

namespace cartomatic {

// "1.25" for 1.2549.
inline std::string FormatFixed2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// "(1.25, -3.00)".
inline std::string FormatPoint2(const Eigen::Vector2d& p) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x(), p.y());
  return buf;
}

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_TEXT_FORMAT_H_
