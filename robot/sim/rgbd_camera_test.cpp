#include "robot/sim/rgbd_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robot/sim/test_worlds.h"
#include "robot/sim/world3d_catalogue.h"

namespace cartomatic::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Two rooms (6 x 4 m inside, 4 cm cells), a door, a glass pane and objects.
struct Scene {
  Scene() : world(MakeGrid()), world3d(Make(world)) {}
  static Grid2D<uint8_t> MakeGrid() {
    Grid2D<uint8_t> g = testing::BoxRoom(6.0, 4.0, 0.04);
    for (int j = 0; j < g.height(); ++j) g.at(76, j) = g.at(77, j) = 100;
    for (int j = 40; j < 65; ++j) g.at(76, j) = g.at(77, j) = 0;
    return g;
  }
  static World3D Make(const World& world) {
    World3DDescription d = DefaultDescription(world);
    d.materials.push_back(Material{"glass", {170, 200, 205}, Texture::kPlain, 0.1, true, "glass"});
    d.materials.push_back(
        Material{"bricks", {168, 84, 60}, Texture::kBricks, 0.45, false, "brick"});
    for (int j = 75; j < 95; ++j) d.cell_material.at(76, j) = d.cell_material.at(77, j) = 2;
    for (int i = 1; i < 76; ++i) d.cell_material.at(i, 99) = 3;
    for (const auto& [name, x, y, yaw] : {std::tuple{"chair", 2.2, 1.0, 0.3},
                                          {"ball", 2.5, 2.6, 0.0},
                                          {"bin", 1.0, 0.4, 0.0},
                                          {"table", 4.5, 2.0, 0.5},
                                          {"box", 2.8, 1.8, 0.2}}) {
      d.objects.push_back(MakeObject(*FindObjectClass(name), {x, y}, yaw));
    }
    auto w = World3D::Create(world, std::move(d));
    CARTO_CHECK(w.ok());
    return std::move(w).value();
  }
  World world;
  World3D world3d;
};

// Fraction of sampled pixels whose noise-free depth matches the exact 3D ray
// cast within 1 mm (both "no measurement" counts as a match).
double AgreementWithExactCast(const Scene& s, const Pose2& pose, const Eigen::Isometry3d& mount,
                              const KinectOptions& options, int samples) {
  const RgbdFrame f = RenderRgbd(s.world3d, pose, mount, options, nullptr);
  const Eigen::Isometry3d cam = LiftPose2(pose) * mount;
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> u(0, f.intrinsics.width - 1), v(0, f.intrinsics.height - 1);
  int good = 0;
  for (int k = 0; k < samples; ++k) {
    const int pu = u(rng), pv = v(rng);
    const Eigen::Vector3d dir = cam.linear() * f.intrinsics.Ray(pu, pv);
    const SurfaceHit hit = s.world3d.CastExact(cam.translation(), dir, 100.0);
    const double expected =
        hit.kind != SurfaceKind::kNone && hit.t >= options.depth_min && hit.t <= options.depth_max
            ? hit.t
            : 0.0;
    const double got = f.DepthMm(pu, pv) / 1000.0;
    if (std::abs(got - expected) <= 1e-3) ++good;
  }
  return static_cast<double>(good) / samples;
}

TEST(RgbdCameraTest, LevelRendererAgreesWithExactRayCast) {
  const Scene s;
  KinectOptions o;
  for (const Pose2& pose :
       {Pose2(0.8, 2.0, 0.0), Pose2(1.0, 1.0, 0.6), Pose2(5.5, 3.0, 3.5), Pose2(3.0, 3.6, -1.2)}) {
    EXPECT_GE(AgreementWithExactCast(s, pose, NominalCameraInRobot(), o, 3000), 0.99)
        << pose.DebugString();
  }
}

TEST(RgbdCameraTest, TiltedRendererAgreesWithExactRayCast) {
  const Scene s;
  KinectOptions o;
  o.width = 320;
  o.height = 240;
  const Eigen::Isometry3d mount = CameraInRobot(0.1, 0.02, 0.47, 4 * kDeg, -5 * kDeg, 3 * kDeg);
  EXPECT_FALSE(IsLevelCamera(mount));
  for (const Pose2& pose : {Pose2(0.8, 2.0, 0.0), Pose2(1.0, 1.0, 0.6), Pose2(5.5, 3.0, 3.5)}) {
    EXPECT_GE(AgreementWithExactCast(s, pose, mount, o, 3000), 0.99) << pose.DebugString();
  }
}

TEST(RgbdCameraTest, SeesFloorWallsObjectsAndThroughGlass) {
  const Scene s;
  KinectOptions o;
  o.width = 160;
  o.height = 120;
  const RgbdFrame f =
      RenderRgbd(s.world3d, Pose2(0.8, 2.0, 0.0), NominalCameraInRobot(), o, nullptr);
  ASSERT_TRUE(f.Validate().ok());
  EXPECT_NEAR(f.intrinsics.fx, 160 * 0.5 / std::tan(28.5 * kDeg), 1e-9);
  // The bottom row sees the floor, the top row (above the walls' top) nothing.
  EXPECT_GT(f.DepthMm(80, 119), 500);
  // A camera 0.3 m from a wall measures nothing (below 0.5 m).
  const RgbdFrame near =
      RenderRgbd(s.world3d, Pose2(5.75, 2.0, 0.0), NominalCameraInRobot(), o, nullptr);
  EXPECT_EQ(near.DepthMm(80, 60), 0);
  // Through the glass pane (cells 76-77, y 3.0..3.8 m): the room beyond.
  const RgbdFrame glass =
      RenderRgbd(s.world3d, Pose2(1.7, 3.4, 0.0), CameraInRobot(0, 0, 0.45, 0, 0, 0), o, nullptr);
  // Row 60 of 120 is half a pixel below the axis: depth = horizontal distance.
  EXPECT_NEAR(glass.DepthMm(80, 60) / 1000.0, 6.04 - 1.7, 0.002)
      << "the far wall of the second room";
}

TEST(RgbdCameraTest, DepthNoiseFollowsKhoshelhamElberink) {
  const Scene s;
  KinectOptions o;
  o.width = 160;
  o.height = 120;
  std::mt19937_64 rng(5);
  // Level camera (at x = 0.08) facing the dividing wall (x = 3.04).
  const Pose2 pose(0.0, 0.3, 0.0);
  const RgbdFrame clean = RenderRgbd(s.world3d, pose, NominalCameraInRobot(), o, nullptr);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 40; ++k) {
    const RgbdFrame f = RenderRgbd(s.world3d, pose, NominalCameraInRobot(), o, &rng);
    for (int v = 40; v < 80; v += 4) {
      for (int u = 70; u < 90; u += 2) {
        if (clean.DepthMm(u, v) == 0 || f.DepthMm(u, v) == 0) continue;
        const double e = (f.DepthMm(u, v) - clean.DepthMm(u, v)) / 1000.0;
        sum += e;
        sum2 += e * e;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 1000);
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  const double z = clean.DepthMm(80, 60) / 1000.0;
  ASSERT_NEAR(z, 2.96, 0.01);
  // σ_z = 1.43e-3 z² = 12.5 mm at 2.96 m, plus the 1/8 px quantisation
  // (step z² / (8 f b) = 25.2 mm, uniform: 7.3 mm rms): ~14.5 mm together.
  EXPECT_NEAR(sigma, 0.015, 0.004);
  EXPECT_LT(std::abs(mean), 0.003);
}

TEST(RgbdCameraTest, ColourIsShadedMaterialColour) {
  const Scene s;
  KinectOptions o;
  o.width = 80;
  o.height = 60;
  const RgbdFrame f =
      RenderRgbd(s.world3d, Pose2(0.8, 0.6, 0.0), NominalCameraInRobot(), o, nullptr);
  // The default wall paint (225, 222, 210) facing -x: ambient only, attenuated.
  const size_t i = 3 * (30 * 80 + 40);
  EXPECT_GT(f.rgb[i], 60);
  EXPECT_LT(f.rgb[i], 225);
  EXPECT_GE(f.rgb[i], f.rgb[i + 2]);  // Warm white stays warm.
}

TEST(KinectOptionsTest, BadOptionsNameTheField) {
  KinectOptions o;
  o.width = 0;
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_THAT(o.Validate().message(), ::testing::HasSubstr("size 0 x 480"));
  o = KinectOptions();
  o.depth_max = 0.1;
  EXPECT_THAT(o.Validate().message(), ::testing::HasSubstr("depth range"));
}

}  // namespace
}  // namespace cartomatic::sim
