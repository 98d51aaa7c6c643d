#include "shared/core/wavefront.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>
#include <queue>
#include <random>
#include <vector>

namespace cartomatic {
namespace {

constexpr double kRes = 0.1;
constexpr double kSqrt2 = std::numbers::sqrt2;
constexpr float kInf = Wavefront::kUnreached;

Grid2D<uint8_t> Open(int w, int h) {
  return Grid2D<uint8_t>(MapLimits(kRes, Eigen::Vector2d::Zero(), w, h), 1);
}

// Reference: textbook Dijkstra with a binary heap over the same graph (a
// diagonal step is allowed unless both cells it passes between are blocked),
// in double precision.
Grid2D<double> ReferenceDijkstra(const Grid2D<uint8_t>& passable,
                                 const std::vector<CellIndex>& sources, bool eight_connected) {
  const double inf = std::numeric_limits<double>::infinity();
  Grid2D<double> dist(passable.limits(), inf);
  auto open = [&](int i, int j) { return passable.ValueOr(CellIndex(i, j), 0) != 0; };
  using Entry = std::pair<double, int64_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  for (const CellIndex& s : sources) {
    if (!open(s.x(), s.y())) continue;
    dist.at(s) = 0.0;
    heap.push({0.0, passable.limits().Index(s)});
  }
  while (!heap.empty()) {
    const auto [d, index] = heap.top();
    heap.pop();
    const CellIndex c = passable.limits().IndexToCell(index);
    if (d > dist.at(c)) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const bool diagonal = dx != 0 && dy != 0;
        if (diagonal && !eight_connected) continue;
        const int i = c.x() + dx, j = c.y() + dy;
        if (!open(i, j)) continue;
        if (diagonal && !open(c.x() + dx, c.y()) && !open(c.x(), c.y() + dy)) continue;
        const double nd = d + (diagonal ? kSqrt2 : 1.0) * passable.limits().resolution();
        if (nd < dist.at(i, j)) {
          dist.at(i, j) = nd;
          heap.push({nd, passable.limits().Index(CellIndex(i, j))});
        }
      }
    }
  }
  return dist;
}

TEST(WavefrontTest, MatchesBinaryHeapDijkstraOnRandomGrids) {
  for (uint32_t seed = 0; seed < 12; ++seed) {
    std::mt19937 rng(seed);
    const int w = 30 + static_cast<int>(rng() % 50), h = 20 + static_cast<int>(rng() % 50);
    Grid2D<uint8_t> passable = Open(w, h);
    std::bernoulli_distribution blocked(0.05 + 0.05 * (seed % 5));
    for (auto& v : passable.data()) v = !blocked(rng);
    std::vector<CellIndex> sources;
    for (uint32_t k = 0; k <= seed % 4; ++k) {
      sources.emplace_back(static_cast<int>(rng() % w), static_cast<int>(rng() % h));
    }
    const bool eight = seed % 3 != 0;
    const Wavefront wf = Wavefront::Propagate(passable, sources, {.eight_connected = eight});
    const Grid2D<double> ref = ReferenceDijkstra(passable, sources, eight);
    for (size_t k = 0; k < ref.data().size(); ++k) {
      const float got = wf.distances().data()[k];
      if (std::isinf(ref.data()[k])) {
        ASSERT_EQ(got, kInf) << "seed " << seed << " cell " << k;
      } else {
        ASSERT_NEAR(got, ref.data()[k], 1e-5) << "seed " << seed << " cell " << k;
      }
    }
  }
}

TEST(WavefrontTest, StraightAndDiagonalDistancesInOpenSpace) {
  const Grid2D<uint8_t> passable = Open(40, 30);
  const std::vector<CellIndex> source = {CellIndex(5, 5)};
  const Wavefront wf = Wavefront::Propagate(passable, source);
  EXPECT_FLOAT_EQ(wf.Distance(CellIndex(5, 5)), 0.0f);
  EXPECT_NEAR(wf.Distance(CellIndex(35, 5)), 30 * kRes, 1e-5);
  EXPECT_NEAR(wf.Distance(CellIndex(5, 29)), 24 * kRes, 1e-5);
  EXPECT_NEAR(wf.Distance(CellIndex(25, 25)), 20 * kSqrt2 * kRes, 1e-5);
  // Octile distance: 7 diagonal then 13 straight steps.
  EXPECT_NEAR(wf.Distance(CellIndex(25, 12)), (13 + 7 * kSqrt2) * kRes, 1e-5);
  EXPECT_EQ(wf.Distance(CellIndex(-1, 0)), kInf);
  EXPECT_EQ(wf.settled_cells(), 40 * 30);
}

TEST(WavefrontTest, FourConnectedGivesManhattanDistance) {
  const Grid2D<uint8_t> passable = Open(20, 20);
  const std::vector<CellIndex> source = {CellIndex(2, 3)};
  const Wavefront wf = Wavefront::Propagate(passable, source, {.eight_connected = false});
  EXPECT_NEAR(wf.Distance(CellIndex(12, 10)), 17 * kRes, 1e-5);
}

// An L-shaped wall: a vertical arm at i = 10 for j <= 14 and a horizontal arm
// at j = 14 for 10 <= i <= 17. From (5, 5) to (15, 5), inside the L, the path
// must round the top of the vertical arm at (10, 15) and the end of the
// horizontal arm at (18, 14): octile legs (5, 5)->(10, 15) = 5 + 5 sqrt2,
// (10, 15)->(17, 15) = 7, (17, 15)->(18, 14) = sqrt2,
// (18, 14)->(15, 5) = 6 + 3 sqrt2.
TEST(WavefrontTest, ShortestPathAroundAnLShapedWall) {
  Grid2D<uint8_t> passable = Open(25, 25);
  for (int j = 0; j <= 14; ++j) passable.at(10, j) = 0;
  for (int i = 10; i <= 17; ++i) passable.at(i, 14) = 0;
  const std::vector<CellIndex> source = {CellIndex(5, 5)};
  const Wavefront wf = Wavefront::Propagate(passable, source);
  EXPECT_NEAR(wf.Distance(CellIndex(15, 5)), (18 + 9 * kSqrt2) * kRes, 1e-5);
  EXPECT_EQ(wf.Distance(CellIndex(10, 5)), kInf);  // A wall cell.
}

// A one-cell staircase wall (cells (i, i)) separates the two triangles: no
// diagonal step squeezes between two blocked cells.
TEST(WavefrontTest, DoesNotLeakThroughADiagonalWall) {
  Grid2D<uint8_t> passable = Open(20, 20);
  for (int i = 0; i < 20; ++i) passable.at(i, i) = 0;
  const std::vector<CellIndex> source = {CellIndex(15, 2)};
  const Wavefront wf = Wavefront::Propagate(passable, source);
  EXPECT_LT(wf.Distance(CellIndex(19, 0)), kInf);
  EXPECT_EQ(wf.Distance(CellIndex(2, 15)), kInf);
}

TEST(WavefrontTest, MultipleSourcesTakeTheNearest) {
  const Grid2D<uint8_t> passable = Open(30, 5);
  const std::vector<CellIndex> sources = {CellIndex(0, 2), CellIndex(29, 2)};
  const Wavefront wf = Wavefront::Propagate(passable, sources);
  EXPECT_NEAR(wf.Distance(CellIndex(10, 2)), 10 * kRes, 1e-5);
  EXPECT_NEAR(wf.Distance(CellIndex(20, 2)), 9 * kRes, 1e-5);
}

TEST(WavefrontTest, IgnoresBlockedAndOutsideSources) {
  Grid2D<uint8_t> passable = Open(10, 10);
  passable.at(3, 3) = 0;
  const std::vector<CellIndex> sources = {CellIndex(3, 3), CellIndex(-2, 4), CellIndex(10, 0)};
  const Wavefront wf = Wavefront::Propagate(passable, sources);
  for (float d : wf.distances().data()) EXPECT_EQ(d, kInf);
  EXPECT_EQ(wf.settled_cells(), 0);
}

// Paper §V: "the propagation of a wavefront is stopped when it encounters its
// location". Every cell strictly closer than the stop cell is exact, the rest
// is exact or unreached, never a wrong upper bound, and less work is done.
TEST(WavefrontTest, StopAtKeepsEveryCloserCellExact) {
  std::mt19937 rng(7);
  Grid2D<uint8_t> passable = Open(80, 60);
  std::bernoulli_distribution blocked(0.15);
  for (auto& v : passable.data()) v = !blocked(rng);
  const std::vector<CellIndex> source = {CellIndex(10, 10)};
  passable.at(source[0]) = 1;
  const CellIndex stop(40, 30);
  passable.at(stop) = 1;
  const Wavefront full = Wavefront::Propagate(passable, source);
  const Wavefront stopped = Wavefront::Propagate(passable, source, {}, stop);
  const float d_stop = full.Distance(stop);
  ASSERT_LT(d_stop, kInf);
  EXPECT_EQ(stopped.Distance(stop), d_stop);
  int reached = 0, dropped = 0;
  for (size_t k = 0; k < full.distances().data().size(); ++k) {
    const float f = full.distances().data()[k], s = stopped.distances().data()[k];
    if (f < d_stop) {
      ASSERT_EQ(s, f) << "cell " << k;
    } else if (s != kInf) {
      ASSERT_EQ(s, f) << "cell " << k;
    }
    reached += s != kInf;
    dropped += f != kInf && s == kInf;
  }
  EXPECT_GT(dropped, 0);
  EXPECT_LT(stopped.settled_cells(), full.settled_cells());
  EXPECT_GT(reached, 0);
}

TEST(WavefrontTest, StopAtASourceSettlesOnlyIt) {
  const Grid2D<uint8_t> passable = Open(20, 20);
  const std::vector<CellIndex> source = {CellIndex(4, 4)};
  const Wavefront wf = Wavefront::Propagate(passable, source, {}, CellIndex(4, 4));
  EXPECT_EQ(wf.Distance(CellIndex(4, 4)), 0.0f);
  EXPECT_EQ(wf.Distance(CellIndex(5, 4)), kInf);
  EXPECT_EQ(wf.settled_cells(), 1);
}

TEST(WavefrontTest, UnreachableStopAtPropagatesTheWholeComponent) {
  Grid2D<uint8_t> passable = Open(20, 20);
  passable.at(19, 19) = 0;
  const std::vector<CellIndex> source = {CellIndex(0, 0)};
  const Wavefront wf = Wavefront::Propagate(passable, source, {}, CellIndex(19, 19));
  EXPECT_EQ(wf.settled_cells(), 20 * 20 - 1);
}

TEST(WavefrontTest, MaxDistanceStopsTheWaveWithExactCellsInside) {
  const Grid2D<uint8_t> passable = Open(100, 10);
  const std::vector<CellIndex> source = {CellIndex(0, 5)};
  const Wavefront wf = Wavefront::Propagate(passable, source, {.max_distance = 2.0});
  EXPECT_NEAR(wf.Distance(CellIndex(20, 5)), 2.0, 1e-5);
  EXPECT_NEAR(wf.Distance(CellIndex(15, 5)), 1.5, 1e-5);
  EXPECT_EQ(wf.Distance(CellIndex(60, 5)), kInf);
  EXPECT_LT(wf.settled_cells(), 100 * 10 / 2);
}

TEST(WavefrontTest, IsDeterministic) {
  std::mt19937 rng(3);
  Grid2D<uint8_t> passable = Open(64, 64);
  std::bernoulli_distribution blocked(0.2);
  for (auto& v : passable.data()) v = !blocked(rng);
  const std::vector<CellIndex> sources = {CellIndex(1, 1), CellIndex(50, 40)};
  const Wavefront a = Wavefront::Propagate(passable, sources);
  const Wavefront b = Wavefront::Propagate(passable, sources);
  EXPECT_EQ(a.distances().data(), b.distances().data());
}

TEST(WavefrontTest, EmptyGridIsFine) {
  const Grid2D<uint8_t> passable = Open(0, 0);
  const std::vector<CellIndex> sources = {CellIndex(0, 0)};
  const Wavefront wf = Wavefront::Propagate(passable, sources);
  EXPECT_EQ(wf.settled_cells(), 0);
  EXPECT_EQ(wf.Distance(CellIndex(0, 0)), kInf);
}

}  // namespace
}  // namespace cartomatic
