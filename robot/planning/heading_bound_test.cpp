// Issue 17 §2: the heading bound (heading_bound.h) is a lower bound on the
// planner's optimal cost from sampled states, and exact (weight 1) planning
// finds the same optimum with it as without it, with fewer expansions.
#include "robot/planning/heading_bound.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "robot/planning/lattice_planner.h"

namespace cartomatic::planning {
namespace {

constexpr double kRes = 0.05;  // Fine map cells (m).
constexpr double kInf = std::numeric_limits<double>::infinity();

// An 8 x 5 m office: a dividing wall with a 0.9 m door and a pillar.
DistanceMap Office() {
  Grid2D<uint8_t> obstacles(MapLimits(kRes, Eigen::Vector2d::Zero(), 160, 100), 1);
  const auto set = [&](double x0, double y0, double x1, double y1, uint8_t value) {
    for (int j = 0; j < obstacles.height(); ++j) {
      for (int i = 0; i < obstacles.width(); ++i) {
        const Eigen::Vector2d c = obstacles.limits().CellCenter(CellIndex(i, j));
        if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) obstacles.at(i, j) = value;
      }
    }
  };
  set(0.2, 0.2, 7.8, 4.8, 0);
  set(3.9, 0.2, 4.1, 4.8, 1);
  set(3.9, 3.6, 4.1, 4.5, 0);
  set(1.5, 1.5, 2.2, 2.5, 1);
  return DistanceMap::ComputeExact(obstacles, 2.0);
}

LatticePlannerOptions Exact() {
  LatticePlannerOptions o;
  o.heuristic_weight = 1.0;
  o.octile_correction = true;             // Strictly admissible: optimal.
  o.time_budget = std::chrono::hours(1);  // Budgeted in expansions only.
  return o;
}

TEST(HeadingBoundTest, NeverExceedsTheOptimalCostFromSampledStates) {
  const DistanceMap map = Office();
  LatticePlanner planner(map, Exact());
  HeadingBound bound(planner.primitives(), planner.heading_bound_grids());
  EXPECT_GT(bound.num_edges(), 0);
  const MapLimits& lattice = planner.passable().limits();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.5, 7.5), uy(0.5, 4.5), ua(-3.1, 3.1);
  std::uniform_int_distribution<int> uv(0, 2);
  int checked = 0, tight = 0;
  while (checked < 30) {
    PlanRequest r;
    r.start = Pose2(ux(rng), uy(rng), ua(rng));
    r.start_speed = planner.primitives().speed(uv(rng));
    r.goal = Eigen::Vector2d(ux(rng), uy(rng));
    if (checked % 3 == 0) r.goal_heading = ua(rng);
    const PlanResult plan = planner.Plan(r, Heuristic::kWavefront);
    if (!plan.ok()) continue;  // Start or goal in an inflated obstacle, or no stop in reach.
    const CellIndex start = lattice.WorldToCell(plan.trajectory.front().pose.translation());
    const CellIndex goal = lattice.WorldToCell(plan.trajectory.back().pose.translation());
    const int start_heading = NearestHeading(plan.trajectory.front().pose.theta());
    const int goal_heading = r.goal_heading ? NearestHeading(*r.goal_heading) : -1;
    bound.Start(goal, goal_heading, start);
    const double b = bound.Bound(start, start_heading, kInf);  // Exact relaxed cost.
    EXPECT_LE(b, plan.cost + 1e-9) << checked;
    EXPECT_GT(b, 0.0);
    tight += b >= 0.9 * plan.cost;
    // Any state of the search reads a bound no larger than the exact one.
    EXPECT_LE(bound.Bound(start, start_heading, -kInf), b);
    ++checked;
  }
  // Turns, walls and the penalty are in it: 17 of the 30 bounds are within
  // 10 % of the optimum (measured).
  EXPECT_GE(tight, 14);
}

TEST(HeadingBoundTest, ExactSearchFindsTheSameOptimumWithFewerExpansions) {
  const DistanceMap map = Office();
  LatticePlannerOptions with = Exact();
  with.heading_bound = true;
  LatticePlanner before(map, Exact());
  LatticePlanner after(map, with);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(0.5, 7.5), uy(0.5, 4.5), ua(-3.1, 3.1);
  int64_t expansions_before = 0, expansions_after = 0;
  int planned = 0;
  while (planned < 16) {
    PlanRequest r;
    r.start = Pose2(ux(rng), uy(rng), ua(rng));
    r.goal = Eigen::Vector2d(ux(rng), uy(rng));
    if (planned % 4 == 0) r.goal_heading = ua(rng);
    const PlanResult a = before.Plan(r, Heuristic::kWavefront);
    if (!a.ok()) continue;
    const PlanResult b = after.Plan(r, Heuristic::kWavefront);
    ASSERT_TRUE(b.ok()) << b.message;
    EXPECT_NEAR(b.cost, a.cost, 1e-6 * a.cost) << planned;
    EXPECT_GT(b.stats.heading_expansions, 0);
    expansions_before += a.stats.expansions;
    expansions_after += b.stats.expansions;
    ++planned;
  }
  EXPECT_LT(expansions_after, expansions_before / 3)
      << expansions_after << " vs " << expansions_before;
}

TEST(HeadingBoundTest, UnreachableGoalIsInfinite) {
  const DistanceMap map = Office();
  LatticePlanner planner(map, Exact());
  HeadingBound bound(planner.primitives(), planner.heading_bound_grids());
  const MapLimits& lattice = planner.passable().limits();
  // A cell of the wall rim around the floor can never be reached: the search
  // exhausts the floor and says so.
  const CellIndex goal = lattice.WorldToCell(Eigen::Vector2d(1.0, 1.0));
  const CellIndex start = lattice.WorldToCell(Eigen::Vector2d(7.0, 1.0));
  ASSERT_TRUE(planner.passable().at(goal) && planner.passable().at(start));
  bound.Start(goal, -1, start);
  EXPECT_LT(bound.Bound(start, 0, kInf), kInf);            // Through the door.
  EXPECT_EQ(bound.Bound(CellIndex(0, 0), 0, kInf), kInf);  // In the wall rim.
}

}  // namespace
}  // namespace cartomatic::planning
