#include "shared/core/distance_map.h"

#include <gmock/gmock.h>

#include <array>
#include <random>

namespace cartomatic {
namespace {

// Brute-force oracle: min over all obstacles of the Euclidean cell distance.
Grid2D<float> BruteForce(const Grid2D<uint8_t>& obstacles, double max_distance) {
  const double res = obstacles.limits().resolution();
  Grid2D<float> out(obstacles.limits(), static_cast<float>(max_distance));
  for (int j = 0; j < obstacles.height(); ++j)
    for (int i = 0; i < obstacles.width(); ++i) {
      double best = max_distance;
      for (int q = 0; q < obstacles.height(); ++q)
        for (int p = 0; p < obstacles.width(); ++p)
          if (obstacles.at(p, q)) best = std::min(best, std::hypot(p - i, q - j) * res);
      out.at(i, j) = static_cast<float>(best);
    }
  return out;
}

Grid2D<uint8_t> RandomObstacles(int w, int h, double density, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution b(density);
  Grid2D<uint8_t> g(MapLimits(0.05, Eigen::Vector2d::Zero(), w, h), 0);
  for (auto& v : g.data()) v = b(rng);
  return g;
}

TEST(DistanceMapTest, ExactMatchesBruteForce) {
  for (uint32_t seed = 0; seed < 6; ++seed) {
    const auto obstacles = RandomObstacles(37, 23, seed % 2 ? 0.02 : 0.005, seed);
    const double max_d = 100.0;  // Larger than the grid: no clamping.
    const DistanceMap exact = DistanceMap::ComputeExact(obstacles, max_d);
    const Grid2D<float> oracle = BruteForce(obstacles, max_d);
    for (size_t k = 0; k < oracle.data().size(); ++k) {
      ASSERT_NEAR(exact.distances().data()[k], oracle.data()[k], 1e-4) << "seed " << seed;
    }
  }
}

TEST(DistanceMapTest, ExactOnLongGrids) {
  // 9000 cells long: squared distances pass 2^24, beyond float's integers.
  Grid2D<uint8_t> obstacles(MapLimits(1.0, Eigen::Vector2d::Zero(), 9000, 3), 0);
  const std::array<int, 4> at = {0, 3001, 3002, 8999};
  for (int x : at) obstacles.at(x, 1) = 1;
  const Grid2D<float> sq = SquaredDistanceTransform(obstacles);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 9000; i += 7) {
      double best = 1e30;
      for (int x : at) best = std::min(best, double(i - x) * (i - x) + double(j - 1) * (j - 1));
      ASSERT_EQ(sq.at(i, j), static_cast<float>(best)) << i << "," << j;
    }
}

TEST(DistanceMapTest, EmptyGridIsAtMaximumEverywhere) {
  const Grid2D<uint8_t> none(MapLimits(0.05, Eigen::Vector2d::Zero(), 10, 10), 0);
  const DistanceMap d = DistanceMap::ComputeExact(none, 0.5);
  for (float v : d.distances().data()) EXPECT_FLOAT_EQ(v, 0.5f);
}

// The paper's look-up-table update (b) equals the exact recompute (a),
// clamped at the LUT radius, whatever order obstacles arrive in.
TEST(DistanceMapTest, IncrementalLutEqualsExactClampedAtRadius) {
  for (uint32_t seed = 0; seed < 8; ++seed) {
    const auto obstacles = RandomObstacles(150, 90, 0.001 + 0.004 * (seed % 4), 100 + seed);
    // 0.3 m at 0.05 m: 0.3 / 0.05 rounds to 5.999..., the LUT must keep 6 rings.
    const double max_d = std::array<double, 4>{0.15, 0.3, 0.35, 0.55}[seed % 4];
    DistanceMap incremental(obstacles.limits(), max_d);
    std::vector<CellIndex> cells;
    for (int j = 0; j < obstacles.height(); ++j)
      for (int i = 0; i < obstacles.width(); ++i)
        if (obstacles.at(i, j)) cells.emplace_back(i, j);
    std::shuffle(cells.begin(), cells.end(), std::mt19937(seed));
    for (const auto& c : cells) incremental.AddObstacle(c);
    const DistanceMap exact = DistanceMap::ComputeExact(obstacles, max_d);
    for (size_t k = 0; k < obstacles.data().size(); ++k) {
      ASSERT_NEAR(incremental.distances().data()[k], exact.distances().data()[k], 1e-5)
          << "seed " << seed << " cell " << k;
    }
  }
}

TEST(DistanceMapTest, RemoveObstacleRestoresExactMap) {
  auto obstacles = RandomObstacles(80, 60, 0.01, 42);
  const double max_d = 0.4;
  DistanceMap incremental = DistanceMap::ComputeExact(obstacles, max_d);
  std::mt19937 rng(1);
  int removed = 0;
  for (int j = 0; j < obstacles.height() && removed < 20; ++j)
    for (int i = 0; i < obstacles.width() && removed < 20; ++i)
      if (obstacles.at(i, j) && rng() % 2) {
        obstacles.at(i, j) = 0;
        incremental.RemoveObstacle(CellIndex(i, j));
        ++removed;
      }
  ASSERT_EQ(removed, 20);
  const DistanceMap exact = DistanceMap::ComputeExact(obstacles, max_d);
  for (size_t k = 0; k < obstacles.data().size(); ++k) {
    ASSERT_NEAR(incremental.distances().data()[k], exact.distances().data()[k], 1e-5) << k;
  }
}

TEST(DistanceMapTest, InterpolatesBetweenCellCentres) {
  Grid2D<uint8_t> obstacles(MapLimits(1.0, Eigen::Vector2d::Zero(), 10, 3), 0);
  obstacles.at(0, 1) = 1;
  const DistanceMap d = DistanceMap::ComputeExact(obstacles, 20.0);
  // Along row 1 the distance is linear in x: halfway between centres 3 and 4.
  EXPECT_NEAR(d.Interpolate({4.0, 1.5}), 3.5, 1e-9);
  EXPECT_NEAR(d.Interpolate({0.5, 1.5}), 0.0, 1e-9);
  EXPECT_NEAR(d.Interpolate({-50.0, 1.5}), 20.0, 1e-9);  // Outside: max.
}

TEST(DistanceMapTest, RegridKeepsValuesAtTheSameWorldPlace) {
  Grid2D<uint8_t> obstacles(MapLimits(0.1, Eigen::Vector2d::Zero(), 20, 20), 0);
  obstacles.at(5, 5) = 1;
  DistanceMap d = DistanceMap::ComputeExact(obstacles, 0.5);
  const Eigen::Vector2d p(0.75, 0.55);
  const float before = d.At(d.limits().WorldToCell(p));
  d.Regrid(MapLimits(0.1, Eigen::Vector2d(-1.0, -2.0), 40, 50));
  EXPECT_FLOAT_EQ(d.At(d.limits().WorldToCell(p)), before);
  EXPECT_TRUE(d.IsObstacle(d.limits().WorldToCell({0.55, 0.55})));
  // An obstacle at the old border now reaches the cells beyond it.
  Grid2D<uint8_t> edge(MapLimits(0.1, Eigen::Vector2d::Zero(), 20, 20), 0);
  edge.at(0, 10) = 1;
  DistanceMap e = DistanceMap::ComputeExact(edge, 0.5);
  e.Regrid(MapLimits(0.1, Eigen::Vector2d(-1.0, 0.0), 30, 20));
  EXPECT_NEAR(e.At(CellIndex(7, 10)), 0.3, 1e-6);  // World x = -0.25, 3 cells left of it.
  d.AddObstacle(d.limits().WorldToCell({-0.95, -1.95}));
  EXPECT_FLOAT_EQ(d.At(CellIndex(0, 0)), 0.0f);
  // And eastwards: the re-stamp must use the old limits, not the new ones
  // (it read 0.3, the radius, at two cells past the old east border).
  Grid2D<uint8_t> east(MapLimits(0.1, Eigen::Vector2d::Zero(), 20, 20), 0);
  east.at(19, 10) = 1;
  DistanceMap f = DistanceMap::ComputeExact(east, 0.3);
  f.Regrid(MapLimits(0.1, Eigen::Vector2d::Zero(), 40, 20));
  EXPECT_NEAR(f.At(CellIndex(21, 10)), 0.2, 1e-6);
}

// Sub-cell points (rgbd11): each cell holds the obstacle point nearest to its
// centre, exactly (brute force over the obstacles' points), through adds,
// moved points, removals and a regrid.
TEST(DistanceMapTest, SubCellPointsAreTheNearestObstaclePoints) {
  const MapLimits limits(0.05, Eigen::Vector2d(-1.0, 2.0), 40, 30);
  DistanceMap d(limits, 0.3);
  d.EnableSubCellPoints();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<CellIndex> cells;
  for (int k = 0; k < 60; ++k) {
    const CellIndex c(static_cast<int>(u(rng) * 40), static_cast<int>(u(rng) * 30));
    const Eigen::Vector2d p =
        limits.origin() + Eigen::Vector2d(c.x() + u(rng), c.y() + u(rng)) * limits.resolution();
    d.AddObstacle(c, p);
    cells.push_back(c);
  }
  for (int k = 0; k < 10; ++k) d.RemoveObstacle(cells[k]);
  for (int k = 10; k < 20; ++k) {
    d.MoveObstaclePoint(cells[k], limits.CellCenter(cells[k]) + Eigen::Vector2d(0.02, -0.02));
  }
  auto check = [](const DistanceMap& m, const std::vector<CellIndex>& obstacle_cells) {
    const MapLimits& l = m.limits();
    const double r = std::floor(0.3 / l.resolution() + 1e-9);
    int compared = 0;
    for (int j = 0; j < l.height(); ++j) {
      for (int i = 0; i < l.width(); ++i) {
        const Eigen::Vector2d centre(i + 0.5, j + 0.5);
        double best = INFINITY;
        for (const CellIndex& c : obstacle_cells) {
          if (!m.IsObstacle(c)) continue;
          const Eigen::Vector2d g = l.WorldToGrid(m.ObstaclePoint(c));
          best = std::min(best, (g - centre).norm());
        }
        const size_t k = static_cast<size_t>(j) * l.width() + i;
        const float* q = &m.nearest_points()[DistanceMap::kPointStride * k];
        if (best > r) {
          EXPECT_EQ(q[0], DistanceMap::kNoNearestPoint) << i << "," << j;
          continue;
        }
        ASSERT_NE(q[0], DistanceMap::kNoNearestPoint) << i << "," << j;
        EXPECT_NEAR((Eigen::Vector2d(q[0], q[1]) - centre).norm(), best, 1e-4) << i << "," << j;
        ++compared;
      }
    }
    EXPECT_GT(compared, 300);
  };
  check(d, cells);
  EXPECT_NEAR(d.ObstaclePoint(cells[12]).x(), limits.CellCenter(cells[12]).x() + 0.02, 1e-6);
  // A regrid moves the points with their cells (world positions unchanged).
  const Eigen::Vector2d before = d.ObstaclePoint(cells[30]);
  d.Regrid(MapLimits(0.05, Eigen::Vector2d(-2.0, 1.5), 70, 50));
  std::vector<CellIndex> moved;
  for (const CellIndex& c : cells) moved.push_back(c + CellIndex(20, 10));
  EXPECT_NEAR((d.ObstaclePoint(moved[30]) - before).norm(), 0.0, 1e-5);
  check(d, moved);
}

}  // namespace
}  // namespace cartomatic
