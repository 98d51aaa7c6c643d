// SE(2) rigid transform (after Cartographer's transform/rigid_transform.h).
// Convention: x forward, y left, yaw counter-clockwise in radians. A Pose2 maps
// points from its child frame into its parent frame: p_parent = T * p_child.
#ifndef CARTOMATIC_SHARED_CORE_POSE2_H_
#define CARTOMATIC_SHARED_CORE_POSE2_H_

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <string>

namespace cartomatic {

// Wraps an angle into [-pi, pi).
inline double NormalizeAngle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a - std::numbers::pi;
}

inline double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }
inline double RadToDeg(double rad) { return rad * 180.0 / std::numbers::pi; }

class Pose2 {
 public:
  Pose2() = default;
  Pose2(double x, double y, double theta) : translation_(x, y) { SetRotation(theta); }
  Pose2(const Eigen::Vector2d& translation, double theta) : translation_(translation) {
    SetRotation(theta);
  }

  static Pose2 Identity() { return Pose2(); }

  const Eigen::Vector2d& translation() const { return translation_; }
  double x() const { return translation_.x(); }
  double y() const { return translation_.y(); }
  // Normalised to [-pi, pi).
  double theta() const { return theta_; }
  double cos_theta() const { return cos_; }
  double sin_theta() const { return sin_; }

  Pose2 inverse() const {
    const Eigen::Vector2d t(-(cos_ * x() + sin_ * y()), -(-sin_ * x() + cos_ * y()));
    return Pose2(t, -theta_);
  }

  // Composition: (a * b) applies b first, then a.
  Pose2 operator*(const Pose2& rhs) const {
    return Pose2((*this) * rhs.translation_, theta_ + rhs.theta_);
  }

  // Transforms a point from the child frame into the parent frame.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    return Eigen::Vector2d(cos_ * p.x() - sin_ * p.y() + x(), sin_ * p.x() + cos_ * p.y() + y());
  }

  std::string DebugString() const;

 private:
  void SetRotation(double theta) {
    theta_ = NormalizeAngle(theta);
    cos_ = std::cos(theta_);
    sin_ = std::sin(theta_);
  }

  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
  double theta_ = 0.0;
  double cos_ = 1.0;
  double sin_ = 0.0;
};

// Relative pose of b in the frame of a: a^-1 * b.
inline Pose2 Between(const Pose2& a, const Pose2& b) { return a.inverse() * b; }

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_POSE2_H_
