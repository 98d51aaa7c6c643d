#include "robot/planning/lattice_planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "shared/testing/matchers.h"

namespace cartomatic::planning {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kRes = 0.05;  // Fine map cells (m).

// A hand-carved floor: all wall, then free rectangles.
class Floor {
 public:
  Floor(double width, double height)
      : obstacles_(MapLimits(kRes, Eigen::Vector2d::Zero(), static_cast<int>(width / kRes),
                             static_cast<int>(height / kRes)),
                   1) {}
  // Sets the cells whose centres lie in [x0, x1] x [y0, y1] to `value`.
  Floor& Set(double x0, double y0, double x1, double y1, uint8_t value) {
    for (int j = 0; j < obstacles_.height(); ++j) {
      for (int i = 0; i < obstacles_.width(); ++i) {
        const Eigen::Vector2d c = obstacles_.limits().CellCenter(CellIndex(i, j));
        if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) obstacles_.at(i, j) = value;
      }
    }
    return *this;
  }
  Floor& Carve(double x0, double y0, double x1, double y1) { return Set(x0, y0, x1, y1, 0); }
  Floor& Wall(double x0, double y0, double x1, double y1) { return Set(x0, y0, x1, y1, 1); }
  DistanceMap Distances() const { return DistanceMap::ComputeExact(obstacles_, 2.0); }

 private:
  Grid2D<uint8_t> obstacles_;
};

// Advances 1 ms every time it is read.
class SteppingClock final : public Clock {
 public:
  Time Now() const override { return now_ += std::chrono::milliseconds(1); }

 private:
  mutable Time now_;
};

PlanRequest Request(double x0, double y0, double theta, double x1, double y1) {
  PlanRequest r;
  r.start = Pose2(x0, y0, theta);
  r.goal = Eigen::Vector2d(x1, y1);
  return r;
}

// Every sample and the midpoint between samples clear of the inflated walls,
// measured on the distance map directly.
void ExpectClear(const Trajectory& trajectory, const DistanceMap& map, double radius) {
  ASSERT_FALSE(trajectory.empty());
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Eigen::Vector2d p = trajectory[i].pose.translation();
    ASSERT_GE(map.At(map.limits().WorldToCell(p)), radius)
        << "sample " << i << " at " << p.x() << ", " << p.y();
    if (i > 0) {
      const Eigen::Vector2d m = 0.5 * (p + trajectory[i - 1].pose.translation());
      ASSERT_GE(map.At(map.limits().WorldToCell(m)), radius - 0.5 * kRes);
    }
  }
}

void ExpectWithinLimits(const Trajectory& trajectory, const LatticeOptions& o) {
  ASSERT_GE(trajectory.size(), 2u);
  EXPECT_EQ(trajectory.front().t, 0.0);
  EXPECT_EQ(trajectory.front().v, 0.0);
  EXPECT_EQ(trajectory.back().v, 0.0);
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const TrajectoryPoint& s = trajectory[i];
    EXPECT_GE(s.v, 0.0);
    EXPECT_LE(s.v, o.speeds.back() + 1e-9);
    EXPECT_LE(TrackSpeedFor(s.v, s.w, o.limits), o.limits.max_track_speed + 1e-9) << i;
    if (i == 0) continue;
    const TrajectoryPoint& r = trajectory[i - 1];
    const double dt = s.t - r.t;
    ASSERT_GT(dt, 0.0) << i;
    EXPECT_LE(std::abs(s.v - r.v) / dt, o.limits.max_track_acceleration + 1e-6) << i;
    // Drivable: the motion between samples is what (v, w) integrate to.
    const double moved = (s.pose.translation() - r.pose.translation()).norm();
    EXPECT_NEAR(moved, 0.5 * (s.v + r.v) * dt, 1e-4) << i;
    EXPECT_NEAR(NormalizeAngle(s.pose.theta() - r.pose.theta()), s.w * dt, 1e-6) << i;
  }
}

// Clearance where the trajectory first passes x.
double ClearanceAt(const Trajectory& trajectory, const DistanceMap& map, double x) {
  for (const TrajectoryPoint& s : trajectory) {
    if (s.pose.x() >= x) return map.Interpolate(s.pose.translation());
  }
  return 0.0;
}

// Length of the shortest path from a to b that wraps around the disc of
// radius r at c clockwise-from-a (tangent, arc, tangent).
double TautStringLength(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        const Eigen::Vector2d& c, double r) {
  const Eigen::Vector2d ca = a - c, cb = b - c;
  const double angle_a = std::atan2(ca.y(), ca.x());
  double angle_b = std::atan2(cb.y(), cb.x());
  while (angle_b < angle_a) angle_b += 2 * std::numbers::pi;  // Counter-clockwise from a.
  const double wrap = angle_b - angle_a - std::acos(r / ca.norm()) - std::acos(r / cb.norm());
  return std::sqrt(ca.squaredNorm() - r * r) + std::sqrt(cb.squaredNorm() - r * r) +
         r * std::max(0.0, wrap);
}

TEST(LatticePlannerTest, StraightCorridorPathIsTheOptimum) {
  const DistanceMap map = Floor(6.0, 2.0).Carve(0.1, 0.65, 5.9, 1.45).Distances();
  LatticePlannerOptions options;
  options.heuristic_weight = 1.0;  // The optimum.
  LatticePlanner planner(map, options);
  const PlanResult plan = planner.Plan(Request(0.55, 1.05, 0.0, 5.05, 1.05), Heuristic::kWavefront);
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_NEAR(PathLength(plan.trajectory), 4.5, 1e-6);
  // Cruise speed apart from accelerating and braking at 1 m/s² (11.65 s); the
  // lattice changes speed only between its speeds, once per move.
  const double fastest = MinTravelTime(4.5, 0.0, 0.4, 1.0);
  EXPECT_NEAR(fastest, 4.5 / 0.4 + 0.4, 1e-9);
  EXPECT_GE(TrajectoryDuration(plan.trajectory), fastest);
  EXPECT_LE(TrajectoryDuration(plan.trajectory), fastest + 0.5);
  EXPECT_THAT(plan.trajectory.back().pose, testing::IsNearly(Pose2(5.05, 1.05, 0.0), 1e-9));
}

TEST(LatticePlannerTest, CornerPathCloseToTheShortestPathAroundTheInflatedCorner) {
  // An L: east along y in [0.2, 1.4], then north along x in [3.8, 5.0].
  const DistanceMap map =
      Floor(5.4, 5.4).Carve(0.2, 0.2, 5.0, 1.4).Carve(3.8, 0.2, 5.0, 5.2).Distances();
  LatticePlannerOptions options;
  options.penalty_weight = 0.0;  // The pure time-optimal path for this check.
  LatticePlanner planner(map, options);
  const PlanResult plan = planner.Plan(Request(0.85, 0.85, 0.0, 4.45, 4.45), Heuristic::kWavefront);
  ASSERT_TRUE(plan.ok()) << plan.message;
  // The shortest path: the taut string around the inner corner (3.8, 1.4)
  // inflated by the radius. The lattice (16 headings, arcs only at 0.25 m/s,
  // so the fastest path keeps its heading longer) may add a few percent.
  const double taut =
      TautStringLength({0.85, 0.85}, {4.45, 4.45}, {3.8, 1.4}, options.inflation_radius);
  const double length = PathLength(plan.trajectory);
  EXPECT_GE(length, taut - 0.01);
  EXPECT_LE(length, 1.06 * taut);
  ExpectClear(plan.trajectory, map, options.inflation_radius);
}

// A room with a dividing wall and a door, and a pillar: the test floor for
// the properties below.
Floor Office() {
  return Floor(8.0, 5.0)
      .Carve(0.2, 0.2, 7.8, 4.8)
      .Wall(3.9, 0.2, 4.1, 4.8)   // Dividing wall ...
      .Carve(3.9, 3.6, 4.1, 4.5)  // ... with a 0.9 m door.
      .Wall(1.5, 1.5, 2.2, 2.5);  // A pillar.
}

TEST(LatticePlannerTest, NoTrajectoryEntersAnInflatedObstacle) {
  const DistanceMap map = Office().Distances();
  LatticePlannerOptions options;
  LatticePlanner planner(map, options);
  const std::vector<PlanRequest> requests = {
      Request(0.6, 0.6, 0.0, 7.3, 0.6), Request(1.0, 4.3, -1.0, 6.0, 1.0),
      Request(2.8, 2.0, std::numbers::pi, 0.6, 2.0), Request(7.4, 4.4, 3.0, 0.6, 0.6),
      Request(1.85, 1.1, 0.0, 1.85, 2.95)};
  for (const Heuristic h : {Heuristic::kEuclidean, Heuristic::kWavefront}) {
    for (const PlanRequest& r : requests) {
      const PlanResult plan = planner.Plan(r, h);
      ASSERT_TRUE(plan.ok()) << plan.message;
      ExpectClear(plan.trajectory, map, options.inflation_radius);
      for (const TrajectoryPoint& s : plan.trajectory) {
        ASSERT_TRUE(planner.IsClear(s.pose.translation()));
      }
    }
  }
}

TEST(LatticePlannerTest, TrajectoriesRespectSpeedAndAccelerationLimits) {
  const DistanceMap map = Office().Distances();
  LatticePlannerOptions options;
  LatticePlanner planner(map, options);
  for (const PlanRequest& r : {Request(0.6, 0.6, 0.0, 7.3, 0.6), Request(1.0, 4.3, -1.0, 6.0, 1.0),
                               Request(2.8, 2.0, std::numbers::pi, 0.6, 2.0)}) {
    const PlanResult plan = planner.Plan(r, Heuristic::kWavefront);
    ASSERT_TRUE(plan.ok()) << plan.message;
    ExpectWithinLimits(plan.trajectory, options.lattice);
    EXPECT_NEAR(plan.trajectory.back().pose.x(), r.goal.x(), 0.0501 * std::numbers::sqrt2);
    EXPECT_NEAR(plan.trajectory.back().pose.y(), r.goal.y(), 0.0501 * std::numbers::sqrt2);
  }
}

TEST(LatticePlannerTest, HeuristicsAgreeOnTheCostAndTheWavefrontExpandsLeast) {
  const DistanceMap map = Office().Distances();
  LatticePlannerOptions options;
  options.heuristic_weight = 1.0;
  options.octile_correction = true;  // Strictly admissible.
  LatticePlanner planner(map, options);
  const PlanRequest request = Request(1.0, 1.0, 0.0, 6.5, 1.0);  // Through the door.
  const PlanResult none = planner.Plan(request, Heuristic::kNone);
  const PlanResult euclid = planner.Plan(request, Heuristic::kEuclidean);
  const PlanResult wave = planner.Plan(request, Heuristic::kWavefront);
  ASSERT_TRUE(none.ok() && euclid.ok() && wave.ok());
  // Admissible heuristics: the same optimum on the lattice.
  EXPECT_NEAR(euclid.cost, none.cost, 1e-6 * none.cost);
  EXPECT_NEAR(wave.cost, none.cost, 1e-6 * none.cost);
  EXPECT_LT(wave.stats.expansions, euclid.stats.expansions);
  EXPECT_LT(euclid.stats.expansions, none.stats.expansions);
  EXPECT_GT(wave.stats.wavefront_cells, 0);
  EXPECT_EQ(none.stats.wavefront_cells, 0);
}

TEST(LatticePlannerTest, DefaultWeightedSearchStaysWithinItsCostBound) {
  const DistanceMap map = Office().Distances();
  LatticePlannerOptions exact;
  exact.heuristic_weight = 1.0;
  exact.octile_correction = true;
  LatticePlanner optimal(map, exact);
  LatticePlanner fast(map, {});
  for (const PlanRequest& r : {Request(1.0, 1.0, 0.0, 6.5, 1.0), Request(7.4, 4.4, 3.0, 0.6, 0.6),
                               Request(2.8, 2.0, std::numbers::pi, 0.6, 2.0)}) {
    const PlanResult best = optimal.Plan(r, Heuristic::kNone);
    for (const Heuristic h : {Heuristic::kEuclidean, Heuristic::kWavefront}) {
      const PlanResult plan = fast.Plan(r, h);
      ASSERT_TRUE(best.ok() && plan.ok());
      EXPECT_GE(plan.cost, best.cost - 1e-9);
      // Weight x the octile excess of the wavefront distance.
      EXPECT_LE(plan.cost, LatticePlannerOptions().heuristic_weight * 1.0824 * best.cost);
    }
  }
}

TEST(LatticePlannerTest, ObstaclePenaltyKeepsTheTrajectoryAwayFromWalls) {
  // Start and goal close to the south wall of an open room.
  const DistanceMap map = Floor(6.0, 4.0).Carve(0.2, 0.2, 5.8, 3.8).Distances();
  const PlanRequest request = Request(0.65, 0.45, 0.0, 5.35, 0.45);
  LatticePlannerOptions options;
  options.heuristic_weight = 1.0;  // Optimal paths, so only the cost differs.
  LatticePlannerOptions plain = options;
  plain.penalty_weight = 0.0;
  LatticePlanner without(map, plain);
  LatticePlanner with(map, options);
  const PlanResult a = without.Plan(request, Heuristic::kWavefront);
  const PlanResult b = with.Plan(request, Heuristic::kWavefront);
  ASSERT_TRUE(a.ok() && b.ok());
  // Halfway: hugging the wall without the penalty, well off it with.
  EXPECT_LT(ClearanceAt(a.trajectory, map, 3.0), 0.3) << ClearanceAt(a.trajectory, map, 3.0);
  EXPECT_GT(ClearanceAt(b.trajectory, map, 3.0), 0.45) << ClearanceAt(b.trajectory, map, 3.0);
}

TEST(LatticePlannerTest, HonoursTheGoalHeading) {
  const DistanceMap map = Office().Distances();
  LatticePlanner planner(map, {});
  PlanRequest request = Request(0.6, 0.6, 0.0, 3.0, 3.0);
  request.goal_heading = -std::numbers::pi / 2;
  const PlanResult plan = planner.Plan(request, Heuristic::kWavefront);
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_NEAR(plan.trajectory.back().pose.theta(), -std::numbers::pi / 2, 1e-9);
}

TEST(LatticePlannerTest, Deterministic) {
  const DistanceMap map = Office().Distances();
  LatticePlanner planner(map, {});
  const PlanRequest request = Request(1.0, 4.3, -1.0, 6.0, 1.0);
  const PlanResult a = planner.Plan(request, Heuristic::kWavefront);
  planner.Plan(Request(0.6, 0.6, 0.0, 7.3, 0.6), Heuristic::kNone);
  const PlanResult b = planner.Plan(request, Heuristic::kWavefront);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory[i].t, b.trajectory[i].t);
    EXPECT_EQ(a.trajectory[i].pose.translation(), b.trajectory[i].pose.translation());
  }
  EXPECT_EQ(a.stats.expansions, b.stats.expansions);
}

TEST(LatticePlannerFailureTest, StartOccupied) {
  const DistanceMap map = Office().Distances();
  LatticePlanner planner(map, {});
  for (const Eigen::Vector2d& start : {Eigen::Vector2d(4.0, 1.0),      // In the wall.
                                       Eigen::Vector2d(0.3, 1.0),      // Too close to it.
                                       Eigen::Vector2d(-1.0, 1.0)}) {  // Off the map.
    const PlanResult plan =
        planner.Plan(Request(start.x(), start.y(), 0.0, 6.0, 1.0), Heuristic::kWavefront);
    EXPECT_EQ(plan.outcome, PlanOutcome::kStartOccupied);
    EXPECT_THAT(plan.status(), StatusIs(StatusCode::kFailedPrecondition, HasSubstr("start (")));
    EXPECT_TRUE(plan.trajectory.empty());
  }
}

TEST(LatticePlannerFailureTest, GoalOccupied) {
  const DistanceMap map = Office().Distances();
  LatticePlanner planner(map, {});
  const PlanResult plan = planner.Plan(Request(1.0, 1.0, 0.0, 1.85, 2.0), Heuristic::kWavefront);
  EXPECT_EQ(plan.outcome, PlanOutcome::kGoalOccupied);
  EXPECT_THAT(plan.status(), StatusIs(StatusCode::kFailedPrecondition, HasSubstr("goal (1.85")));
}

TEST(LatticePlannerFailureTest, NoPathToAClosedRoom) {
  // The dividing wall without its door.
  const DistanceMap map =
      Floor(4.0, 2.0).Carve(0.2, 0.2, 3.8, 1.8).Wall(1.9, 0.0, 2.1, 2.0).Distances();
  LatticePlanner planner(map, {});
  for (const Heuristic h : {Heuristic::kNone, Heuristic::kEuclidean, Heuristic::kWavefront}) {
    const PlanResult plan = planner.Plan(Request(0.8, 1.0, 0.0, 3.2, 1.0), h);
    EXPECT_EQ(plan.outcome, PlanOutcome::kNoPath) << HeuristicName(h);
    EXPECT_THAT(plan.status(), StatusIs(StatusCode::kNotFound, HasSubstr("(3.20, 1.00)")));
  }
}

TEST(LatticePlannerFailureTest, ExpansionBudgetExceeded) {
  const DistanceMap map = Office().Distances();
  LatticePlannerOptions options;
  options.max_expansions = 100;
  LatticePlanner planner(map, options);
  const PlanResult plan = planner.Plan(Request(1.0, 1.0, 0.0, 6.5, 1.0), Heuristic::kNone);
  EXPECT_EQ(plan.outcome, PlanOutcome::kBudgetExceeded);
  EXPECT_THAT(plan.status(), StatusIs(StatusCode::kDeadlineExceeded, HasSubstr("expansion")));
  EXPECT_LE(plan.stats.expansions, 101);
}

TEST(LatticePlannerFailureTest, TimeBudgetExceeded) {
  const DistanceMap map = Office().Distances();
  LatticePlannerOptions options;
  options.time_budget = std::chrono::milliseconds(20);
  const SteppingClock clock;  // 1 ms per reading: the budget is a number of clock checks.
  LatticePlanner planner(map, options, &clock);
  const PlanResult plan = planner.Plan(Request(1.0, 1.0, 0.0, 6.5, 1.0), Heuristic::kNone);
  EXPECT_EQ(plan.outcome, PlanOutcome::kBudgetExceeded);
  EXPECT_THAT(plan.status(), StatusIs(StatusCode::kDeadlineExceeded, HasSubstr("time budget")));
  EXPECT_GT(plan.stats.expansions, 0);
}

// Issue 17 §2: the obstacle-free cost table (free_space_heuristic.h).

TEST(FreeSpaceCostTableTest, IsTheObstacleFreeOptimumNearTheGoalAndALowerBoundEverywhere) {
  // An open floor: the planner's optimal cost without penalty is the
  // obstacle-free lattice time, which the table must match (near the goal) or
  // bound from below (at the window's edge, where the escape cap applies).
  const DistanceMap map = Floor(8.0, 8.0).Carve(0.1, 0.1, 7.9, 7.9).Distances();
  LatticePlannerOptions options;
  options.heuristic_weight = 1.0;
  options.penalty_weight = 0.0;
  options.time_budget = std::chrono::hours(1);  // Budgeted in expansions only.
  LatticePlanner planner(map, options);
  const FreeSpaceCostTable table = FreeSpaceCostTable::Build(planner.primitives(), 20);
  const Eigen::Vector2d goal(4.05, 4.05);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> offset(-20, 20);
  std::uniform_int_distribution<int> heading(0, kNumHeadings - 1);
  int exact = 0;
  for (int n = 0; n < 24; ++n) {
    const int dx = offset(rng), dy = offset(rng), h = heading(rng);
    PlanRequest r;
    r.start = Pose2(goal.x() + 0.1 * dx, goal.y() + 0.1 * dy, HeadingAngle(h));
    r.goal = goal;
    const PlanResult plan = planner.Plan(r, Heuristic::kEuclidean);  // Admissible: optimal.
    ASSERT_TRUE(plan.ok()) << plan.message;
    const double bound = table.LowerBound(dx, dy, h, 0);
    EXPECT_LE(bound, plan.cost + 1e-9) << dx << " " << dy << " " << h;
    exact += std::abs(bound - plan.cost) < 1e-5;
  }
  // Near the goal the cap does not bite: most samples are exact.
  EXPECT_GE(exact, 12);
  EXPECT_EQ(table.LowerBound(21, 0, 0, 0), 0.0);
  EXPECT_EQ(table.LowerBound(0, 0, 3, 0), 0.0);
  EXPECT_GT(table.LowerBound(0, 0, 3, 2), 0.0);  // Moving at top speed: must brake.
}

TEST(FreeSpaceCostTableTest, ExactSearchFindsTheSameOptimumWithFewerExpansions) {
  // Sampled problems on the office: weight 1 with the strictly admissible
  // wavefront heuristic, without and with the table.
  const DistanceMap map = Office().Distances();
  LatticePlannerOptions plain;
  plain.heuristic_weight = 1.0;
  plain.octile_correction = true;
  plain.time_budget = std::chrono::hours(1);  // Budgeted in expansions only.
  LatticePlannerOptions table = plain;
  table.free_space_table_radius = 30;
  LatticePlanner before(map, plain);
  LatticePlanner after(map, table);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(0.5, 7.5), uy(0.5, 4.5), ua(-3.1, 3.1);
  int64_t expansions_before = 0, expansions_after = 0;
  int planned = 0;
  while (planned < 12) {
    const PlanRequest r = Request(ux(rng), uy(rng), ua(rng), ux(rng), uy(rng));
    const PlanResult a = before.Plan(r, Heuristic::kWavefront);
    if (!a.ok()) continue;  // Start or goal in an inflated obstacle.
    const PlanResult b = after.Plan(r, Heuristic::kWavefront);
    ASSERT_TRUE(b.ok()) << b.message;
    EXPECT_NEAR(b.cost, a.cost, 1e-6 * a.cost);
    expansions_before += a.stats.expansions;
    expansions_after += b.stats.expansions;
    ++planned;
  }
  // Measured 0.85 of the expansions on this small floor (the table helps
  // within 3 m of the goal only); bench-plan measures the gain on long paths.
  EXPECT_LT(expansions_after, expansions_before * 19 / 20);
}

}  // namespace
}  // namespace cartomatic::planning
