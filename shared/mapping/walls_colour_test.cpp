// The colour cue (walls_colour.h) on synthetic walls and voxel points.
#include "shared/mapping/walls_colour.h"

#include <gtest/gtest.h>

#include <vector>

namespace cartomatic::mapping {
namespace {

// A 4 m wall along x at y = 0 facing +y, typed by the LIDAR.
Wall MakeWall(const std::string& type, double remission) {
  Wall w;
  w.a = Eigen::Vector2d(0.0, 0.0);
  w.b = Eigen::Vector2d(4.0, 0.0);
  w.normal = Eigen::Vector2d(0.0, 1.0);
  w.type = type;
  w.remission = remission;
  w.typed_beams = remission > 0.0 ? 100 : 0;
  w.confidence = 0.9;
  return w;
}

// Points on the face every 4 cm along `until` metres, at three heights, in
// one colour (shaded: the scale darkens it as the renderer does).
std::vector<ColorVoxelPoint> Face(uint8_t r, uint8_t g, uint8_t b, double until = 4.0,
                                  double scale = 0.5) {
  std::vector<ColorVoxelPoint> out;
  for (double x = 0.02; x < until; x += 0.04) {
    for (double z : {0.5, 1.0, 1.5}) {
      ColorVoxelPoint p;
      p.position = Eigen::Vector3f(static_cast<float>(x), 0.01f, static_cast<float>(z));
      p.r = static_cast<uint8_t>(r * scale);
      p.g = static_cast<uint8_t>(g * scale);
      p.b = static_cast<uint8_t>(b * scale);
      p.hits = 3;
      out.push_back(p);
    }
  }
  return out;
}

TEST(WallColourTest, BrickAndPaintsSeparateByChromaWhateverTheShading) {
  for (double scale : {0.35, 0.6, 0.9}) {
    EXPECT_EQ(SampleWallColour(MakeWall("unknown", 0), Face(168, 84, 60, 4.0, scale)).colour_type,
              "brick")
        << scale;
    // The reddest paint of the catalogue, and a white.
    EXPECT_EQ(SampleWallColour(MakeWall("unknown", 0), Face(232, 176, 150, 4.0, scale)).colour_type,
              "plaster")
        << scale;
    EXPECT_EQ(SampleWallColour(MakeWall("unknown", 0), Face(232, 230, 222, 4.0, scale)).colour_type,
              "plaster")
        << scale;
  }
}

TEST(WallColourTest, PointsOffTheFaceOrOutsideTheWallAreNotItsSample) {
  std::vector<ColorVoxelPoint> points = Face(168, 84, 60);
  for (ColorVoxelPoint& p : points) p.position.y() = 0.5f;  // Half a metre in front.
  EXPECT_EQ(SampleWallColour(MakeWall("plaster", 0.7), points).points, 0);
  points = Face(168, 84, 60);
  for (ColorVoxelPoint& p : points) p.position.x() += 5.0f;  // Beyond its end.
  EXPECT_EQ(SampleWallColour(MakeWall("plaster", 0.7), points).points, 0);
  points = Face(168, 84, 60);
  for (ColorVoxelPoint& p : points) p.position.z() = 0.0f;  // Floor.
  EXPECT_EQ(SampleWallColour(MakeWall("plaster", 0.7), points).points, 0);
}

TEST(WallColourTest, ColourRetypesOnlyWeakLidarCalls) {
  const std::vector<ColorVoxelPoint> brick = Face(168, 84, 60);
  const std::vector<ColorVoxelPoint> paint = Face(232, 176, 150);
  std::vector<Wall> walls = {
      MakeWall("unknown", 0.0),   // No remission evidence: colour decides.
      MakeWall("brick", 0.52),    // Within 0.05 of the 0.55 boundary: weak.
      MakeWall("brick", 0.45),    // A clear brick remission: stays.
      MakeWall("plaster", 0.80),  // A clear plaster remission: stays.
  };
  std::vector<ColorVoxelPoint> points;
  for (const auto& p : brick) points.push_back(p);
  Result<WallColourStats> s = ApplyWallColour(std::span<Wall>(walls.data(), 1), points);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(walls[0].type, "brick");
  s = ApplyWallColour(std::span<Wall>(walls.data() + 1, 1), paint);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(walls[1].type, "plaster");
  EXPECT_EQ(s->retyped, 1);
  s = ApplyWallColour(std::span<Wall>(walls.data() + 2, 1), paint);
  EXPECT_EQ(walls[2].type, "brick");
  EXPECT_EQ(s->retyped, 0);
  EXPECT_EQ(s->sampled, 1);
  s = ApplyWallColour(std::span<Wall>(walls.data() + 3, 1), brick);
  EXPECT_EQ(walls[3].type, "plaster");
}

TEST(WallColourTest, AThinSampleKeepsTheLidarType) {
  // Only the first 0.5 m of the 4 m wall seen: coverage 1/8 < 0.5.
  std::vector<Wall> walls = {MakeWall("unknown", 0.0)};
  Result<WallColourStats> s = ApplyWallColour(walls, Face(168, 84, 60, 0.5));
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->sampled, 0);
  EXPECT_EQ(walls[0].type, "unknown");
}

TEST(WallColourTest, BadOptionsAreNamed) {
  std::vector<Wall> walls = {MakeWall("unknown", 0.0)};
  WallColourOptions o;
  o.max_height = 0.1;
  Result<WallColourStats> s = ApplyWallColour(walls, {}, o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("min_height"), std::string::npos) << s.status().ToString();
}

}  // namespace
}  // namespace cartomatic::mapping
