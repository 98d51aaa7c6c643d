#include "robot/exploration/allocator.h"

#include <gmock/gmock.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>

#include "robot/exploration/greedy_utility_allocator.h"
#include "robot/exploration/hungarian_allocator.h"
#include "robot/exploration/minpos_allocator.h"
#include "robot/exploration/minpos_ranks.h"
#include "robot/exploration/nearest_frontier_allocator.h"
#include "robot/exploration/test_maps.h"
#include "shared/testing/matchers.h"

namespace cartomatic::exploration {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;
using namespace ::cartomatic::exploration::testing;

const ExplorationMapOptions kMapOptions{.robot_radius = 0.15};

// A hall with two corridors into the unknown: A to the east (frontier at
// i = 44), B to the north (frontier at j = 54). Robot 0 at (18, 15) is 26
// cells from A and 37 + 2 sqrt2 from B; robot 1 at (16, 17) is 27 + sqrt2
// from A and 37 from B. Both are nearer to A, but robot 1 is first for B.
struct TwoCorridors {
  TwoCorridors() : map(Build()), frontiers(DetectFrontiers(map, robots)) {}
  static ExplorationMap Build() {
    Grid2D<uint8_t> g = UnknownMap(60, 70);
    Room(&g, 5, 5, 25, 25);
    Fill(&g, 25, 12, 45, 19, kWallCell);
    Fill(&g, 25, 13, 45, 18, kFreeCell);  // Corridor A.
    Fill(&g, 12, 25, 19, 55, kWallCell);
    Fill(&g, 13, 25, 18, 55, kFreeCell);  // Corridor B.
    return BuildExplorationMap(g, kMapOptions);
  }
  AllocationInput Input(int own) const {
    return AllocationInput{
        .passable = map.passable, .robot_cells = robots, .own = own, .frontiers = frontiers};
  }
  // "A" or "B" for an assignment.
  std::string Corridor(const Result<Assignment>& a) const {
    if (!a.ok()) return a.status().ToString();
    return frontiers[a->frontier].target.x() >= 40 ? "A" : "B";
  }

  std::vector<CellIndex> robots = {CellIndex(18, 15), CellIndex(16, 17)};
  ExplorationMap map;
  std::vector<Frontier> frontiers;
};

TEST(AllocatorTest, TwoCloseRobotsSplitUnderMinPosAndShareUnderNearest) {
  const TwoCorridors world;
  ASSERT_EQ(world.frontiers.size(), 2u);
  const auto minpos = CreateAllocator("minpos");
  const auto nearest = CreateAllocator("nearest");
  ASSERT_THAT(minpos, IsOk());
  ASSERT_THAT(nearest, IsOk());
  EXPECT_EQ(world.Corridor((*minpos)->Allocate(world.Input(0))), "A");
  EXPECT_EQ(world.Corridor((*minpos)->Allocate(world.Input(1))), "B");
  EXPECT_EQ(world.Corridor((*nearest)->Allocate(world.Input(0))), "A");
  EXPECT_EQ(world.Corridor((*nearest)->Allocate(world.Input(1))), "A");
  const Result<Assignment> r1 = (*minpos)->Allocate(world.Input(1));
  ASSERT_THAT(r1, IsOk());
  EXPECT_EQ(r1->rank, 0);
  EXPECT_NEAR(r1->cost, 3.7, 1e-4);  // 37 cells straight up corridor B.
}

TEST(AllocatorTest, GreedySplitsTheTwoRobotsToo) {
  const TwoCorridors world;
  const GreedyUtilityAllocator greedy;
  EXPECT_EQ(world.Corridor(greedy.Allocate(world.Input(0))), "A");
  EXPECT_EQ(world.Corridor(greedy.Allocate(world.Input(1))), "B");
}

TEST(AllocatorTest, BothMinPosCostMethodsAndASharedMatrixAgree) {
  const TwoCorridors world;
  const CostMatrix shared =
      CostsFromRobotWavefronts(world.map.passable, world.robots, world.frontiers);
  for (int own = 0; own < 2; ++own) {
    const MinPosAllocator paper(CostMethod::kFrontierWavefronts);
    const MinPosAllocator robots(CostMethod::kRobotWavefronts);
    AllocationInput with_costs = world.Input(own);
    with_costs.costs = &shared;
    const std::string expected = world.Corridor(paper.Allocate(world.Input(own)));
    EXPECT_EQ(world.Corridor(robots.Allocate(world.Input(own))), expected);
    EXPECT_EQ(world.Corridor(paper.Allocate(with_costs)), expected);
  }
}

// Paper Algorithm 1 on a hand-made matrix: the lowest rank wins over the
// lowest cost.
TEST(MinPosTest, PrefersTheFrontierWhereItIsFirst) {
  CostMatrix c(3, 3);
  const float costs[3][3] = {{5, 2, 9}, {6, 1, 10}, {7, 3, 8}};
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) c.at(k, j) = costs[k][j];
  }
  const std::vector<Frontier> f(3);
  const Result<Assignment> a = AssignMinPos(c, 0, f);
  ASSERT_THAT(a, IsOk());
  EXPECT_EQ(a->frontier, 0);
  EXPECT_EQ(a->rank, 0);
  const Result<Assignment> n = AssignNearestFrontier(c, 0, f);
  ASSERT_THAT(n, IsOk());
  EXPECT_EQ(n->frontier, 1);
  EXPECT_EQ(n->rank, 1);
}

TEST(MinPosTest, BreaksRankTiesByCostThenIndex) {
  CostMatrix c(2, 4);
  const float costs[2][4] = {{5, 4, 4, CostMatrix::kInfinity}, {9, 9, 9, 1}};
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 4; ++j) c.at(k, j) = costs[k][j];
  }
  const std::vector<Frontier> f(4);
  const Result<Assignment> a = AssignMinPos(c, 0, f);
  ASSERT_THAT(a, IsOk());
  EXPECT_EQ(a->frontier, 1);
  EXPECT_FLOAT_EQ(a->cost, 4.0f);
}

// Burgard et al. 2005: once robot 0 takes F0, F1 (0.5 m away) is mostly seen
// already, so robot 1 prefers the fresh F2 although F1 is nearer; without the
// discount it takes F1.
TEST(GreedyUtilityTest, DiscountsFrontiersNearAnAssignedOne) {
  const MapLimits limits(kTestResolution, Eigen::Vector2d::Zero(), 100, 100);
  std::vector<Frontier> f(3);
  f[0].target = CellIndex(10, 10);
  f[1].target = CellIndex(15, 10);
  f[2].target = CellIndex(10, 60);
  CostMatrix c(2, 3);
  for (int k = 0; k < 2; ++k) {
    c.at(k, 0) = 3.0f;
    c.at(k, 1) = 3.5f;
    c.at(k, 2) = 6.0f;
  }
  const GreedyUtilityOptions discounting{.beta = 0.1, .visibility_range = 5.0};
  const GreedyUtilityOptions no_discount{.beta = 0.1, .visibility_range = 0.01};
  const Result<Assignment> r0 = AssignGreedyUtility(c, 0, f, limits, discounting);
  const Result<Assignment> r1 = AssignGreedyUtility(c, 1, f, limits, discounting);
  const Result<Assignment> r1_plain = AssignGreedyUtility(c, 1, f, limits, no_discount);
  ASSERT_THAT(r0, IsOk());
  ASSERT_THAT(r1, IsOk());
  ASSERT_THAT(r1_plain, IsOk());
  EXPECT_EQ(r0->frontier, 0);
  EXPECT_EQ(r1->frontier, 2);
  EXPECT_EQ(r1_plain->frontier, 1);
}

TEST(AllocatorTest, NoFrontierIsATypedFailure) {
  const TwoCorridors world;
  for (const char* name : {"minpos", "nearest", "greedy", "hungarian"}) {
    const auto allocator = CreateAllocator(name);
    ASSERT_THAT(allocator, IsOk());
    AllocationInput none = world.Input(0);
    none.frontiers = {};
    EXPECT_THAT((*allocator)->Allocate(none),
                StatusIs(StatusCode::kNotFound, HasSubstr("no frontier")))
        << name;
    // A robot walled in a closet reaches none of the frontiers.
    Grid2D<uint8_t> g = UnknownMap(60, 70);
    Room(&g, 5, 5, 25, 25);
    Room(&g, 40, 40, 50, 50);
    Fill(&g, 25, 13, 26, 18, kFreeCell);
    const ExplorationMap closet = BuildExplorationMap(g, kMapOptions);
    const std::vector<CellIndex> robots = {CellIndex(45, 45), CellIndex(10, 10)};
    const std::vector<Frontier> f = DetectFrontiers(closet, robots);
    ASSERT_EQ(f.size(), 1u);
    const AllocationInput stuck{
        .passable = closet.passable, .robot_cells = robots, .own = 0, .frontiers = f};
    EXPECT_THAT((*allocator)->Allocate(stuck),
                StatusIs(StatusCode::kNotFound, HasSubstr("robot 0")))
        << name;
  }
}

TEST(AllocatorTest, RejectsABadOwnIndexOrCostMatrix) {
  const TwoCorridors world;
  const MinPosAllocator minpos;
  EXPECT_THAT(minpos.Allocate(world.Input(2)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("own robot index 2")));
  const CostMatrix wrong(1, 2);
  AllocationInput input = world.Input(0);
  input.costs = &wrong;
  EXPECT_THAT(minpos.Allocate(input),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("cost matrix is 1 x 2")));
}

TEST(AllocatorTest, FactoryKnowsFourStrategies) {
  for (const char* name : {"minpos", "nearest", "greedy", "hungarian"}) {
    const auto allocator = CreateAllocator(name);
    ASSERT_THAT(allocator, IsOk());
    EXPECT_EQ((*allocator)->name(), name);
  }
  EXPECT_THAT(
      CreateAllocator("random"),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("minpos, nearest, greedy or hungarian")));
}

// The Hungarian method against every permutation on small random matrices,
// with unreachable pairs, more robots than frontiers and the reverse.
TEST(AllocatorTest, HungarianFindsTheMinimumTotalCost) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> cost(1.0f, 50.0f);
  std::bernoulli_distribution unreachable(0.2);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 5, m = 1 + (trial / 5) % 6;
    CostMatrix c(n, m);
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < m; ++j) c.at(k, j) = unreachable(rng) ? CostMatrix::kInfinity : cost(rng);
    }
    std::vector<int> rows(n);
    std::iota(rows.begin(), rows.end(), 0);
    const std::vector<int> got = MinCostAssignment(c, rows);
    // Brute force: the most pairs first, then the least total cost, over
    // every injective map of robots to frontiers or nothing (-1).
    int best_pairs = -1;
    double best_total = 0.0;
    std::vector<int> pick(n, -1);
    auto search = [&](auto&& self, int k, std::vector<bool>& used, int pairs, double total) {
      if (k == n) {
        if (pairs > best_pairs || (pairs == best_pairs && total < best_total - 1e-3)) {
          best_pairs = pairs;
          best_total = total;
        }
        return;
      }
      self(self, k + 1, used, pairs, total);
      for (int j = 0; j < m; ++j) {
        if (used[j] || c.at(k, j) == CostMatrix::kInfinity) continue;
        used[j] = true;
        self(self, k + 1, used, pairs + 1, total + c.at(k, j));
        used[j] = false;
      }
    };
    std::vector<bool> used(m, false);
    search(search, 0, used, 0, 0.0);
    int pairs = 0;
    double total = 0.0;
    std::vector<bool> taken(m, false);
    for (int k = 0; k < n; ++k) {
      if (got[k] < 0) continue;
      ASSERT_FALSE(taken[got[k]]) << "trial " << trial << ": frontier used twice";
      ASSERT_NE(c.at(k, got[k]), CostMatrix::kInfinity) << "trial " << trial;
      taken[got[k]] = true;
      ++pairs;
      total += c.at(k, got[k]);
    }
    EXPECT_EQ(pairs, best_pairs) << "trial " << trial;
    EXPECT_NEAR(total, best_total, 1e-3) << "trial " << trial;
  }
}

// MinPos against the definition of Bautin, Simonin & Charpillet 2012 (and the
// paper's Algorithm 1), written out independently: RK_ij = number of robots
// strictly closer to F_j than R_i (so equal distances do not count against
// R_i); R_i takes the minimum rank, ties broken by its lower cost C_ij, then
// by the lower frontier index. Integer-valued costs make ties frequent.
TEST(AllocatorTest, MinPosMatchesThePublishedDefinitionOfRankAndTies) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cost(1, 6);
  std::bernoulli_distribution unreachable(0.15);
  int tied_ranks = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 1 + trial % 6, m = 1 + (trial / 6) % 7;
    CostMatrix c(n, m);
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < m; ++j)
        c.at(k, j) = unreachable(rng) ? CostMatrix::kInfinity : static_cast<float>(cost(rng));
    }
    const std::vector<Frontier> f(m);
    for (int i = 0; i < n; ++i) {
      int best = -1, best_rank = 0;
      float best_cost = 0.0f;
      for (int j = 0; j < m; ++j) {
        if (c.at(i, j) == CostMatrix::kInfinity) continue;
        int rank = 0;
        for (int k = 0; k < n; ++k) rank += (k != i && c.at(k, j) < c.at(i, j)) ? 1 : 0;
        if (best < 0 || rank < best_rank || (rank == best_rank && c.at(i, j) < best_cost)) {
          if (best >= 0 && rank == best_rank) ++tied_ranks;
          best = j;
          best_rank = rank;
          best_cost = c.at(i, j);
        }
      }
      const Result<Assignment> got = AssignMinPos(c, i, f);
      if (best < 0) {
        EXPECT_THAT(got, StatusIs(StatusCode::kNotFound, HasSubstr("no frontier")))
            << "trial " << trial;
        continue;
      }
      ASSERT_THAT(got, IsOk()) << "trial " << trial;
      EXPECT_EQ(got->frontier, best) << "trial " << trial << " robot " << i;
      EXPECT_EQ(got->rank, best_rank) << "trial " << trial << " robot " << i;
    }
  }
  EXPECT_GT(tied_ranks, 100);  // The tie-break was exercised.
}

// Three robots, two frontiers: robots 0 and 1 split (1 + 4 is the cheapest
// pair), robot 2, left over, is served in a second round.
TEST(AllocatorTest, HungarianSplitsAndServesExtraRobotsInLaterRounds) {
  CostMatrix c(3, 2);
  c.at(0, 0) = 1.0f, c.at(0, 1) = 10.0f;
  c.at(1, 0) = 2.0f, c.at(1, 1) = 4.0f;
  c.at(2, 0) = 3.0f, c.at(2, 1) = 30.0f;
  const std::vector<Frontier> f(2);
  const Result<Assignment> a0 = AssignHungarian(c, 0, f);
  const Result<Assignment> a1 = AssignHungarian(c, 1, f);
  const Result<Assignment> a2 = AssignHungarian(c, 2, f);
  ASSERT_THAT(a0, IsOk());
  ASSERT_THAT(a1, IsOk());
  ASSERT_THAT(a2, IsOk());
  EXPECT_EQ(a0->frontier, 0);  // 1 + 4 is the cheapest pair of the first round.
  EXPECT_EQ(a1->frontier, 1);
  EXPECT_EQ(a1->rank, 0);
  EXPECT_EQ(a2->frontier, 0);  // Left over: second round, its cheapest.
  EXPECT_EQ(a2->rank, 2);
}

// The pruned K-nearest-robots wave (minpos_ranks.h) gives every robot exactly
// the decision of AssignMinPos on the full matrix of n robot wavefronts: on
// random grids with walls, robots sharing cells, at mirror positions (exact
// ties) and next to each other, frontiers of scattered cells, for K from 1 on
// and with the fallback to the reference forced by a small max_labels.
TEST(MinPosRanksTest, EveryDecisionEqualsTheFullMatrixOnes) {
  std::mt19937 rng(7);
  int decided_by_pruning = 0, decided_wide = 0, decisions = 0, fallbacks = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 8 + static_cast<int>(rng() % 40), h = 8 + static_cast<int>(rng() % 30);
    Grid2D<uint8_t> passable(MapLimits(0.05, Eigen::Vector2d::Zero(), w, h), 1);
    const double walls = (rng() % 4) * 0.1;
    for (uint8_t& v : passable.data()) v = std::uniform_real_distribution<>(0, 1)(rng) >= walls;
    const int n = 1 + static_cast<int>(rng() % 20);  // Over 16: the 64-bit labels.
    std::vector<CellIndex> robots;
    for (int k = 0; k < n; ++k) {
      CellIndex c(static_cast<int>(rng() % w), static_cast<int>(rng() % h));
      if (k > 0 && rng() % 4 == 0) c = robots[rng() % k];                        // The same cell.
      if (k > 0 && rng() % 4 == 0) c = CellIndex(w - 1, h - 1) - robots[k - 1];  // Mirrored.
      robots.push_back(c);
    }
    std::vector<Frontier> frontiers(1 + rng() % 12);
    for (Frontier& f : frontiers) {
      const int cells = 1 + static_cast<int>(rng() % 6);
      for (int c = 0; c < cells; ++c) {
        f.cells.emplace_back(static_cast<int>(rng() % w), static_cast<int>(rng() % h));
      }
      f.target = f.cells.front();
    }
    const CostMatrix full = CostsFromRobotWavefronts(passable, robots, frontiers);
    for (const MinPosRanksOptions options :
         {MinPosRanksOptions{}, MinPosRanksOptions{.first_labels = 1, .max_labels = 1},
          MinPosRanksOptions{.first_labels = 2, .max_labels = 8}}) {
      const MinPosRanksResult got = AssignMinPosAll(passable, robots, frontiers, options);
      ASSERT_EQ(got.decisions.size(), robots.size());
      for (int i = 0; i < n; ++i) {
        const Result<Assignment> want = AssignMinPos(full, i, frontiers);
        const Result<Assignment>& have = got.decisions[i];
        SCOPED_TRACE(::testing::Message() << "trial " << trial << " robot " << i);
        ASSERT_EQ(have.ok(), want.ok());
        ++decisions;
        if (!want.ok()) continue;
        EXPECT_EQ(have->frontier, want->frontier);
        EXPECT_EQ(have->cost, want->cost);  // Bit for bit.
        EXPECT_EQ(have->rank, want->rank);
      }
      decided_by_pruning += n - got.reference_robots;
      if (n > 16) decided_wide += n - got.reference_robots;
      fallbacks += got.reference_robots > 0;
    }
  }
  // Both paths were exercised.
  std::printf(
      "%d of %d decisions by the pruned wave (%d with over 16 robots); %d calls fell back\n",
      decided_by_pruning, decisions, decided_wide, fallbacks);
  EXPECT_GT(decided_by_pruning, decisions / 3);  // Many robots and few frontiers: fallbacks.
  EXPECT_GT(decided_wide, 100);
  EXPECT_GT(fallbacks, 10);
}

}  // namespace
}  // namespace cartomatic::exploration
