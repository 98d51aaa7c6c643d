#include "robot/evaluation/map_accuracy.h"

#include <gmock/gmock.h>

namespace cartomatic::evaluation {
namespace {

Grid2D<uint8_t> Empty(double res, int w, int h) {
  return Grid2D<uint8_t>(MapLimits(res, Eigen::Vector2d::Zero(), w, h), 0);
}

// A 2 x 2 m room with 1-cell walls at 0.05 m.
Grid2D<uint8_t> Room() {
  Grid2D<uint8_t> g = Empty(0.05, 40, 40);
  for (int k = 0; k < 40; ++k) g.at(k, 0) = g.at(k, 39) = g.at(0, k) = g.at(39, k) = 1;
  return g;
}

Grid2D<uint8_t> FreeInside(const Grid2D<uint8_t>& walls) {
  Grid2D<uint8_t> f(walls.limits(), 0);
  for (size_t k = 0; k < f.data().size(); ++k) f.data()[k] = !walls.data()[k];
  return f;
}

TEST(MapAccuracyTest, PerfectMapScoresOne) {
  const Grid2D<uint8_t> walls = Room();
  const MapAccuracy a = CompareWithFloorPlan(walls, FreeInside(walls), walls);
  EXPECT_EQ(a.mapped_obstacles, 156);
  EXPECT_DOUBLE_EQ(a.precision(), 1.0);
  EXPECT_DOUBLE_EQ(a.recall(), 1.0);
}

TEST(MapAccuracyTest, OneCellShiftIsWithinToleranceThreeCellsAreNot) {
  const Grid2D<uint8_t> walls = Room();
  for (int shift : {1, 3}) {
    Grid2D<uint8_t> map = Empty(0.05, 40, 40);
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i + shift < 40; ++i) map.at(i + shift, j) = walls.at(i, j);
    const MapAccuracy a = CompareWithFloorPlan(map, FreeInside(walls), walls);
    if (shift == 1) {
      EXPECT_DOUBLE_EQ(a.precision(), 1.0);
    } else {
      // The two walls along y moved 3 cells: off; the walls along x still match.
      EXPECT_LT(a.precision(), 0.8);
      EXPECT_GT(a.precision(), 0.4);
    }
  }
}

TEST(MapAccuracyTest, RecallCountsOnlyWallsTheMapHasSeen) {
  const Grid2D<uint8_t> walls = Room();
  // The map saw the left half of the room and mapped its walls there.
  Grid2D<uint8_t> map = Empty(0.05, 40, 40), free = Empty(0.05, 40, 40);
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 15; ++i) {
      map.at(i, j) = walls.at(i, j);
      free.at(i, j) = !walls.at(i, j);
    }
  const MapAccuracy a = CompareWithFloorPlan(map, free, walls);
  EXPECT_DOUBLE_EQ(a.precision(), 1.0);
  EXPECT_GT(a.recall(), 0.95);             // Unseen walls are not held against it...
  EXPECT_LT(a.observed_walls, 156 * 0.6);  // ...because they are not counted.
  // Missing a wall the map saw lowers recall.
  for (int j = 1; j < 39; ++j) map.at(0, j) = 0;
  EXPECT_LT(CompareWithFloorPlan(map, free, walls).recall(), 0.6);
}

TEST(MapAccuracyTest, ComparesAcrossResolutions) {
  const Grid2D<uint8_t> walls = Room();  // 0.05 m.
  Grid2D<uint8_t> coarse = Empty(0.1, 20, 20), free = Empty(0.1, 20, 20);
  for (int k = 0; k < 20; ++k)
    coarse.at(k, 0) = coarse.at(k, 19) = coarse.at(0, k) = coarse.at(19, k) = 1;
  for (int j = 1; j < 19; ++j)
    for (int i = 1; i < 19; ++i) free.at(i, j) = 1;
  const MapAccuracy a = CompareWithFloorPlan(coarse, free, walls);
  EXPECT_DOUBLE_EQ(a.precision(), 1.0);
  EXPECT_DOUBLE_EQ(a.recall(), 1.0);
}

}  // namespace
}  // namespace cartomatic::evaluation
