#include "shared/core/grid_traversal.h"

#include <gmock/gmock.h>

#include <random>
#include <vector>

namespace cartomatic {
namespace {

std::vector<CellIndex> Traverse(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  std::vector<CellIndex> cells;
  TraverseGridSegment(a, b, [&](const CellIndex& c) {
    cells.push_back(c);
    return true;
  });
  return cells;
}

// The cells a segment crosses, by dense sampling: a slow, obviously right oracle.
bool SegmentTouchesCell(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const CellIndex& c) {
  // Liang–Barsky clip against the open cell box shrunk by a hair.
  const double eps = 1e-9;
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  const double lo[2] = {c.x() + eps, c.y() + eps};
  const double hi[2] = {c.x() + 1.0 - eps, c.y() + 1.0 - eps};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

TEST(GridTraversalTest, HorizontalAndVertical) {
  const auto cells = Traverse({0.5, 0.5}, {3.5, 0.5});
  ASSERT_EQ(cells.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE((cells[i] == CellIndex(i, 0)).all());
  const auto down = Traverse({0.5, 3.5}, {0.5, -1.5});
  ASSERT_EQ(down.size(), 6u);
  EXPECT_TRUE((down.back() == CellIndex(0, -2)).all());
}

TEST(GridTraversalTest, ChainIsFourConnectedAndEndsAtEndCell) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d a(u(rng), u(rng)), b(u(rng), u(rng));
    const auto cells = Traverse(a, b);
    ASSERT_FALSE(cells.empty());
    EXPECT_TRUE((cells.front() == CellIndex(std::floor(a.x()), std::floor(a.y()))).all());
    EXPECT_TRUE((cells.back() == CellIndex(std::floor(b.x()), std::floor(b.y()))).all());
    for (size_t i = 1; i < cells.size(); ++i) {
      EXPECT_EQ((cells[i] - cells[i - 1]).abs().sum(), 1) << "step " << i << " of ray " << k;
    }
  }
}

TEST(GridTraversalTest, VisitsEveryCellTheSegmentCrosses) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 12.0);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector2d a(u(rng), u(rng)), b(u(rng), u(rng));
    const auto cells = Traverse(a, b);
    for (int j = 0; j < 12; ++j) {
      for (int i = 0; i < 12; ++i) {
        if (!SegmentTouchesCell(a, b, CellIndex(i, j))) continue;
        bool found = false;
        for (const auto& c : cells) found |= (c == CellIndex(i, j)).all();
        EXPECT_TRUE(found) << "ray " << k << " skipped cell " << i << "," << j;
      }
    }
  }
}

TEST(GridTraversalTest, NeverLeaksThroughDiagonalWall) {
  // A one-cell-thick anti-diagonal wall: cells (i, 9 - i).
  auto is_wall = [](const CellIndex& c) { return c.x() + c.y() == 9 && c.x() >= 0 && c.x() <= 9; };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    // Start below the wall, end above it, including exact corner crossings.
    const Eigen::Vector2d a(1.0 + 2.0 * u(rng), 1.0 + 2.0 * u(rng));
    Eigen::Vector2d b(6.0 + 3.0 * u(rng), 6.0 + 3.0 * u(rng));
    if (k % 10 == 0) b = Eigen::Vector2d(7.0, 7.0);  // Through lattice corners.
    bool hit = false;
    TraverseGridSegment(a, b, [&](const CellIndex& c) {
      hit = is_wall(c);
      return !hit;
    });
    EXPECT_TRUE(hit) << "ray " << k << " slipped through the wall";
  }
}

TEST(GridTraversalTest, StopsWhenVisitorSaysSo) {
  int n = 0;
  const bool done =
      TraverseGridSegment({0.5, 0.5}, {9.5, 0.5}, [&](const CellIndex&) { return ++n < 3; });
  EXPECT_FALSE(done);
  EXPECT_EQ(n, 3);
}

}  // namespace
}  // namespace cartomatic
