#include "shared/mapping/color_map3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace cartomatic::mapping {
namespace {

// A plane n . x = d (world frame) with a colour.
struct Plane {
  Eigen::Vector3d n;
  double d = 0.0;
  uint8_t r = 0, g = 0, b = 0;
};

// An exact frame of `planes` seen from `world_from_camera`, with Gaussian
// depth noise of `sigma` m (0: none); millimetre quantisation.
RgbdFrame RenderPlanes(const std::vector<Plane>& planes, const Eigen::Isometry3d& world_from_camera,
                       int width = 160, int height = 120, double sigma = 0.0, uint32_t seed = 1) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromFieldOfView(width, height, 57.0 * std::numbers::pi / 180,
                                                   43.0 * std::numbers::pi / 180);
  f.depth_mm.assign(f.intrinsics.PixelCount(), 0);
  f.rgb.assign(3 * f.intrinsics.PixelCount(), 0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma > 0.0 ? sigma : 1.0);
  const Eigen::Vector3d o = world_from_camera.translation();
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d ray = world_from_camera.linear() * f.intrinsics.Ray(u, v);
      double best = 1e9;
      const Plane* hit = nullptr;
      for (const Plane& p : planes) {
        const double den = p.n.dot(ray);
        if (std::abs(den) < 1e-9) continue;
        const double t = (p.d - p.n.dot(o)) / den;
        if (t > 0.0 && t < best) {
          best = t;
          hit = &p;
        }
      }
      if (hit == nullptr) continue;
      const double z = best + (sigma > 0.0 ? noise(rng) : 0.0);  // Ray has unit z.
      if (z < f.depth_min || z > f.depth_max) continue;
      const size_t i = static_cast<size_t>(v) * width + u;
      f.depth_mm[i] = static_cast<uint16_t>(std::lround(z * 1000.0));
      f.rgb[3 * i] = hit->r;
      f.rgb[3 * i + 1] = hit->g;
      f.rgb[3 * i + 2] = hit->b;
    }
  }
  return f;
}

Eigen::Isometry3d CameraAt(const Pose2& robot, const Eigen::Isometry3d& mount) {
  return LiftPose2(robot) * mount;
}

const Plane kWall{{1, 0, 0}, 2.0, 200, 40, 10};  // x = 2, red.
const Plane kFloor{{0, 0, 1}, 0.0, 90, 90, 90};  // z = 0, grey.

TEST(ColorMap3dTest, WallPointsLieOnThePlaneWithItsColour) {
  ColorMap3d map;
  const Eigen::Isometry3d cam = CameraAt(Pose2(0, 0, 0), NominalCameraInRobot());
  ASSERT_TRUE(map.Insert(RenderPlanes({kWall}, cam), cam).ok());
  const std::vector<ColorVoxelPoint> points = map.Points();
  ASSERT_GT(points.size(), 300u);  // ~2.1 m x 1.6 m of wall at 4 cm.
  double worst = 0.0;
  for (const ColorVoxelPoint& p : points) {
    worst = std::max(worst, std::abs(p.position.x() - 2.0));
    EXPECT_EQ(p.r, 200);
    EXPECT_EQ(p.g, 40);
    EXPECT_EQ(p.b, 10);
  }
  EXPECT_LT(worst, 0.002);  // Millimetre depth quantisation.
  const ColorMap3dStats stats = map.Stats();
  EXPECT_EQ(stats.frames, 1u);
  // The wall goes on below the floor (no floor plane here): those are dropped.
  EXPECT_GT(stats.below_floor, 1000u);
  EXPECT_EQ(stats.points + stats.below_floor, 160u * 120u);
  EXPECT_EQ(stats.exportable_voxels, points.size());
  const Eigen::AlignedBox3d box = map.Bounds();
  EXPECT_NEAR(box.min().x(), 1.96, 0.041);
  EXPECT_NEAR(box.max().x(), 2.04, 0.041);
}

// Mean distance of the exported points to the wall x = wall_x after ten
// frames with depth noise sigma.
double NoisyWallError(double wall_x, double sigma) {
  ColorMap3d map;
  const Plane wall{{1, 0, 0}, wall_x, 200, 40, 10};
  const Eigen::Isometry3d cam = CameraAt(Pose2(0, 0, 0), NominalCameraInRobot());
  for (uint32_t s = 0; s < 10; ++s) {
    CARTO_CHECK(map.Insert(RenderPlanes({wall}, cam, 160, 120, sigma, s + 1), cam).ok());
  }
  double sum = 0.0;
  const std::vector<ColorVoxelPoint> points = map.Points();
  for (const ColorVoxelPoint& p : points) sum += std::abs(p.position.x() - wall_x);
  return sum / static_cast<double>(points.size());
}

TEST(ColorMap3dTest, NoisyFramesAverageToTheSurface) {
  // Mid-voxel (voxels are 4 cm, boundaries at multiples of 0.04): each voxel
  // averages ~90 points and the noise shell beside it is not exported, so
  // 1 cm noise shrinks to ~1 mm (measured 0.9 mm).
  EXPECT_LT(NoisyWallError(2.02, 0.01), 0.002);
  // On a voxel boundary the points split between two voxels and each mean is
  // a half-normal's (0.8 sigma, measured 8.0 mm): the worst case of the
  // partition, bounded.
  EXPECT_LT(NoisyWallError(2.00, 0.01), 0.009);
}

TEST(ColorMap3dTest, FloorIsSnappedAndPointsBelowAreDropped) {
  ColorMap3dOptions options;
  options.floor_tolerance = 0.03;
  ColorMap3d map(options);
  // Pitched 25° down: the lower image sees the floor.
  const Eigen::Isometry3d mount = CameraInRobot(0.08, 0, 0.45, 0, 25 * std::numbers::pi / 180, 0);
  const Eigen::Isometry3d cam = CameraAt(Pose2(0, 0, 0), mount);
  // A floor rendered 2 cm low (within the tolerance) snaps to z = 0.
  const Plane low_floor{{0, 0, 1}, -0.02, 90, 90, 90};
  ASSERT_TRUE(map.Insert(RenderPlanes({kWall, low_floor}, cam), cam).ok());
  ColorMap3dStats stats = map.Stats();
  EXPECT_GT(stats.floor_points, 1000u);
  EXPECT_EQ(stats.below_floor, 0u);
  size_t floor_voxels = 0;
  for (const ColorVoxelPoint& p : map.Points()) {
    EXPECT_GE(p.position.z(), -1e-6);
    if (p.position.z() < 1e-6) ++floor_voxels;
  }
  EXPECT_GT(floor_voxels, 50u);
  // A floor 10 cm low is noise: dropped, counted.
  map.Clear();
  const Plane sunk{{0, 0, 1}, -0.10, 90, 90, 90};
  ASSERT_TRUE(map.Insert(RenderPlanes({kWall, sunk}, cam), cam).ok());
  stats = map.Stats();
  EXPECT_GT(stats.below_floor, 1000u);
  // Only the wall's foot (within the tolerance of z = 0) is snapped.
  EXPECT_LT(stats.floor_points, 1000u);
  for (const ColorVoxelPoint& p : map.Points()) EXPECT_GE(p.position.z(), 0.0);
}

TEST(ColorMap3dTest, HeightCapAndDepthRangeDrop) {
  ColorMap3dOptions options;
  options.max_height = 1.0;
  options.max_depth = 2.5;
  ColorMap3d map(options);
  const Eigen::Isometry3d cam = CameraAt(Pose2(0, 0, 0), NominalCameraInRobot());
  const Plane far_wall{{1, 0, 0}, 3.0, 10, 200, 10};
  ASSERT_TRUE(map.Insert(RenderPlanes({kWall}, cam), cam).ok());
  const ColorMap3dStats stats = map.Stats();
  EXPECT_GT(stats.above_height, 1000u);
  for (const ColorVoxelPoint& p : map.Points()) EXPECT_LE(p.position.z(), 1.0 + 1e-6);
  map.Clear();
  ASSERT_TRUE(map.Insert(RenderPlanes({far_wall}, cam), cam).ok());
  EXPECT_EQ(map.Stats().points, 0u);
  EXPECT_EQ(map.Stats().out_of_range, 160u * 120u);
  EXPECT_TRUE(map.Points().empty());
  EXPECT_TRUE(map.Bounds().isEmpty());
}

TEST(ColorMap3dTest, RebuildAtNewPosesMovesThePoints) {
  ColorMap3d map;
  const Eigen::Isometry3d cam = CameraAt(Pose2(0, 0, 0), NominalCameraInRobot());
  const RgbdFrame frame = RenderPlanes({kWall}, cam);
  // The station re-places the frame after an optimisation moved the robot
  // 0.5 m back and turned it 90°: the wall moves with it.
  const Eigen::Isometry3d moved =
      CameraAt(Pose2(-0.5, 0, std::numbers::pi / 2), NominalCameraInRobot());
  ASSERT_TRUE(map.Insert(frame, cam).ok());
  map.Clear();
  EXPECT_EQ(map.Stats().voxels, 0u);
  ASSERT_TRUE(map.Insert(frame, moved).ok());
  for (const ColorVoxelPoint& p : map.Points()) EXPECT_NEAR(p.position.y(), 2.0, 0.002);
}

TEST(ColorMap3dTest, MinHitsAndDecimatedExportAreDeterministic) {
  ColorMap3dOptions options;
  options.min_hits = 1;
  ColorMap3d one(options);
  options.min_hits = 1000;
  ColorMap3d many(options);
  const Eigen::Isometry3d cam = CameraAt(Pose2(0, 0, 0), NominalCameraInRobot());
  const RgbdFrame frame = RenderPlanes({kWall, kFloor}, cam);
  ASSERT_TRUE(one.Insert(frame, cam).ok());
  ASSERT_TRUE(many.Insert(frame, cam).ok());
  EXPECT_TRUE(many.Points().empty());
  const std::vector<ColorVoxelPoint> all = one.Points();
  const std::vector<ColorVoxelPoint> some = one.Points(100);
  ASSERT_EQ(some.size(), 100u);
  EXPECT_EQ(some.front().position, all.front().position);
  EXPECT_EQ(one.Points(100)[57].position, some[57].position);
  const std::vector<ColorVoxelPoint> centres = one.Points(0, ColorMap3d::PointKind::kVoxelCentre);
  ASSERT_EQ(centres.size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_LE((centres[i].position - all[i].position).cwiseAbs().maxCoeff(), 0.02 + 1e-5);
  }
}

TEST(ColorMap3dTest, BadInputIsRefusedWithTheReason) {
  ColorMap3dOptions options;
  options.voxel_size = 0.0;
  EXPECT_NE(options.Validate().message().find("voxel_size"), std::string::npos);
  options = {};
  options.pixel_stride = 0;
  EXPECT_NE(options.Validate().message().find("pixel_stride"), std::string::npos);
  options = {};
  options.min_depth = 3.0;
  options.max_depth = 2.0;
  EXPECT_NE(options.Validate().message().find("depth range"), std::string::npos);
  options = {};
  options.min_hits = 0;
  EXPECT_NE(options.Validate().message().find("min_hits"), std::string::npos);

  ColorMap3d map;
  const Eigen::Isometry3d cam = CameraAt(Pose2(0, 0, 0), NominalCameraInRobot());
  RgbdFrame frame = RenderPlanes({kWall}, cam);
  frame.depth_mm.pop_back();
  EXPECT_EQ(map.Insert(frame, cam).code(), StatusCode::kInvalidArgument);
  frame = RenderPlanes({kWall}, cam);
  Eigen::Isometry3d bad = cam;
  bad.translation().x() = std::nan("");
  EXPECT_EQ(map.Insert(frame, bad).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(map.Stats().frames, 0u);
  EXPECT_EQ(map.Stats().voxels, 0u);
}

}  // namespace
}  // namespace cartomatic::mapping
