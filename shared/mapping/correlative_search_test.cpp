#include "shared/mapping/correlative_search.h"

#include <gmock/gmock.h>

#include <random>

#include "shared/mapping/mapping_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::mapping {
namespace {

using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using testing::EndPoints;
using ::testing::HasSubstr;
using testing::PerfectScan;
using testing::Room;

class CorrelativeSearchTest : public ::testing::Test {
 protected:
  CorrelativeSearchTest()
      : walls_(Room()),
        caster_(Grid2D<uint8_t>(walls_)),
        field_(SearchField::FromDistanceMap(DistanceMap::ComputeExact(walls_, 0.3))) {}

  std::vector<Eigen::Vector2f> Scan(const Pose2& pose) const {
    return EndPoints(PerfectScan(caster_, pose, 0.0));
  }

  Grid2D<uint8_t> walls_;
  RayCaster caster_;
  SearchField field_;
};

TEST_F(CorrelativeSearchTest, MaxGridsBoundTheirBlocksExactly) {
  ASSERT_EQ(field_.levels(), 7);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> ui(-70, field_.limits().width() + 5);
  std::uniform_int_distribution<int> uj(-70, field_.limits().height() + 5);
  for (int h = 1; h < field_.levels(); ++h) {
    for (int trial = 0; trial < 300; ++trial) {
      const CellIndex c(ui(rng), uj(rng));
      uint8_t expected = 0;
      for (int j = 0; j < (1 << h); ++j) {
        for (int i = 0; i < (1 << h); ++i) {
          expected = std::max(expected, field_.At(0, c + CellIndex(i, j)));
        }
      }
      ASSERT_EQ(field_.At(h, c), expected) << "level " << h << " cell " << c.transpose();
    }
  }
  // Obstacles are 1, one cell off exp(-1/2), beyond the radius 0.
  EXPECT_EQ(field_.At(0, CellIndex(0, 10)), 255);
  EXPECT_EQ(field_.At(0, CellIndex(1, 10)), std::lround(255 * std::exp(-0.5)));
  EXPECT_EQ(field_.At(0, CellIndex(40, 60)), 0);
  EXPECT_EQ(field_.At(0, CellIndex(-1, 10)), 0);  // Outside the map.
}

TEST_F(CorrelativeSearchTest, OccupancyGridGivesTheDistanceMapsField) {
  OccupancyGrid grid(walls_.limits());
  for (int j = 0; j < walls_.height(); ++j) {
    for (int i = 0; i < walls_.width(); ++i) {
      if (walls_.at(i, j)) grid.Update(CellIndex(i, j), 3.0);
    }
  }
  const SearchField from_grid = SearchField::FromOccupancyGrid(grid);
  ASSERT_EQ(from_grid.levels(), field_.levels());
  for (int h = 0; h < field_.levels(); ++h) {
    EXPECT_EQ(from_grid.level(h).data(), field_.level(h).data()) << "level " << h;
  }
}

TEST_F(CorrelativeSearchTest, FindsTheTruePoseFarFromTheCentre) {
  const Pose2 truth(3.0, 3.0, 0.3);
  const std::vector<Eigen::Vector2f> points = Scan(truth);
  CorrelativeSearchOptions options;
  options.linear_window = 1.6;
  options.angular_window = DegToRad(85.0);
  options.max_points = 200;
  // Offsets up to 1.5 m and 80 degrees, in every quadrant.
  const std::vector<Pose2> offsets = {{1.2, -0.9, DegToRad(80.0)}, {-1.5, 0.0, DegToRad(-80.0)},
                                      {0.0, 1.5, DegToRad(45.0)},  {-1.0, -1.1, DegToRad(-30.0)},
                                      {0.7, 0.7, DegToRad(-60.0)}, {0.0, 0.0, 0.0}};
  for (const Pose2& offset : offsets) {
    const Pose2 center(truth.translation() + offset.translation(), truth.theta() + offset.theta());
    const CorrelativeMatch m = SearchPose(field_, points, center, options);
    ASSERT_TRUE(m.found) << "offset " << offset.DebugString();
    EXPECT_THAT(m.pose, IsNearly(truth, 0.05)) << "offset " << offset.DebugString();
    EXPECT_GT(m.score, 0.8);
    // The search's score is the exact score of its pose (up to the rounding of
    // a point onto a cell boundary).
    EXPECT_NEAR(ScorePose(field_, points, m.pose), m.score, 0.01);
    // Branch and bound scores a small part of the lattice.
    EXPECT_LT(m.scored, m.lattice / 100) << "offset " << offset.DebugString();
  }
}

TEST_F(CorrelativeSearchTest, BranchAndBoundReturnsTheExhaustiveResult) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int found = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Pose2 truth(3.0 + 1.5 * u(rng), 3.0 + u(rng), u(rng) * 3.0);
    const std::vector<Eigen::Vector2f> points = Scan(truth);
    const Pose2 center(truth.x() + 0.3 * u(rng), truth.y() + 0.3 * u(rng),
                       truth.theta() + 0.2 * u(rng));
    CorrelativeSearchOptions options;
    options.linear_window = 0.4;
    options.angular_window = 0.25;
    options.max_points = 150;
    options.min_score = trial % 3 == 0 ? 0.3 : 0.6;
    const CorrelativeMatch bnb = SearchPose(field_, points, center, options);
    options.branch_and_bound = false;
    const CorrelativeMatch all = SearchPose(field_, points, center, options);
    ASSERT_EQ(bnb.found, all.found) << "trial " << trial;
    EXPECT_EQ(bnb.pose.x(), all.pose.x()) << "trial " << trial;
    EXPECT_EQ(bnb.pose.y(), all.pose.y()) << "trial " << trial;
    EXPECT_EQ(bnb.pose.theta(), all.pose.theta()) << "trial " << trial;
    EXPECT_EQ(bnb.score, all.score) << "trial " << trial;
    EXPECT_EQ(all.scored, all.lattice);
    EXPECT_EQ(bnb.lattice, all.lattice);
    EXPECT_LT(bnb.scored, all.scored);
    found += bnb.found;
  }
  EXPECT_GE(found, 6);  // The comparison covers matches, not only misses.
}

TEST_F(CorrelativeSearchTest, ExcludingTheBestFindsTheDistinctRunnerUp) {
  const Pose2 truth(3.0, 3.0, 0.3);
  const std::vector<Eigen::Vector2f> points = Scan(truth);
  CorrelativeSearchOptions options;
  options.linear_window = 0.8;
  options.angular_window = 0.6;
  options.max_points = 150;
  options.min_score = 0.2;
  const CorrelativeMatch best = SearchPose(field_, points, truth, options);
  ASSERT_TRUE(best.found);
  ASSERT_THAT(best.pose, IsNearly(truth, 0.05));

  SearchExclusion exclusion{.poses = {best.pose}, .linear = 0.3, .angular = 0.2};
  const CorrelativeMatch second = SearchPose(field_, points, truth, options, exclusion);
  ASSERT_TRUE(second.found);
  // Outside the excluded box around the best, and scoring less.
  const Eigen::Vector2d d = second.pose.translation() - best.pose.translation();
  EXPECT_TRUE(std::abs(d.x()) > 0.3 - 1e-9 || std::abs(d.y()) > 0.3 - 1e-9 ||
              std::abs(NormalizeAngle(second.pose.theta() - best.pose.theta())) > 0.2)
      << second.pose.DebugString();
  EXPECT_LT(second.score, best.score);
  // Branch and bound still returns the exhaustive result, and prunes the
  // excluded blocks without scoring them.
  options.branch_and_bound = false;
  const CorrelativeMatch all = SearchPose(field_, points, truth, options, exclusion);
  EXPECT_EQ(second.pose.x(), all.pose.x());
  EXPECT_EQ(second.pose.y(), all.pose.y());
  EXPECT_EQ(second.pose.theta(), all.pose.theta());
  EXPECT_EQ(second.score, all.score);
  EXPECT_LT(second.scored, all.scored / 10);

  // Excluding the whole window leaves nothing.
  options.branch_and_bound = true;
  exclusion.linear = 1.0;
  exclusion.angular = 1.0;
  EXPECT_FALSE(SearchPose(field_, points, truth, options, exclusion).found);
}

TEST_F(CorrelativeSearchTest, WithAPriorBranchAndBoundStaysExact) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int moved = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const Pose2 truth(3.0 + 1.5 * u(rng), 3.0 + u(rng), u(rng) * 3.0);
    const std::vector<Eigen::Vector2f> points = Scan(truth);
    const Pose2 center(truth.x() + 0.3 * u(rng), truth.y() + 0.3 * u(rng),
                       truth.theta() + 0.2 * u(rng));
    CorrelativeSearchOptions options;
    options.linear_window = 0.4;
    options.angular_window = 0.25;
    options.max_points = 150;
    options.min_score = 0.3;
    const CorrelativeMatch plain = SearchPose(field_, points, center, options);
    // A strong prior somewhere in the window pulls the result off the best score.
    options.prior =
        SearchPrior{.pose = Pose2(center.x() + 0.35 * u(rng), center.y() + 0.35 * u(rng),
                                  center.theta() + 0.2 * u(rng)),
                    .translation_weight = 3.0,
                    .rotation_weight = 3.0};
    const CorrelativeMatch bnb = SearchPose(field_, points, center, options);
    options.branch_and_bound = false;
    const CorrelativeMatch all = SearchPose(field_, points, center, options);
    ASSERT_EQ(bnb.found, all.found) << "trial " << trial;
    EXPECT_EQ(bnb.pose.x(), all.pose.x()) << "trial " << trial;
    EXPECT_EQ(bnb.pose.y(), all.pose.y()) << "trial " << trial;
    EXPECT_EQ(bnb.pose.theta(), all.pose.theta()) << "trial " << trial;
    EXPECT_EQ(bnb.objective, all.objective) << "trial " << trial;
    EXPECT_EQ(bnb.score, all.score) << "trial " << trial;
    EXPECT_LE(bnb.objective, bnb.score);
    EXPECT_LE(bnb.score, plain.score);
    EXPECT_LT(bnb.scored, all.scored);
    moved += (bnb.pose.translation() - plain.pose.translation()).norm() > 1e-9;
  }
  EXPECT_GE(moved, 4);  // The prior changed the answer: the comparison covers it.
}

TEST(CorrelativeSearchPriorTest, BreaksTiesAlongACorridorTowardsThePrior) {
  // Two parallel walls, no ends: every shift along x scores the same.
  const MapLimits limits(0.05, Eigen::Vector2d(0.0, 0.0), 200, 60);
  Grid2D<uint8_t> walls(limits, 0);
  for (int i = 0; i < 200; ++i) walls.at(i, 10) = walls.at(i, 50) = 1;
  const SearchField field = SearchField::FromDistanceMap(DistanceMap::ComputeExact(walls, 0.3));
  std::vector<Eigen::Vector2f> points;
  for (int k = -20; k <= 20; ++k) {
    points.emplace_back(0.1f * k, -1.0f);
    points.emplace_back(0.1f * k, 1.0f);
  }
  const Pose2 center(5.0, 1.525, 0.0);  // On the corridor's axis (cell centres).
  CorrelativeSearchOptions options;
  options.linear_window = 1.0;
  options.angular_window = 0.1;
  const CorrelativeMatch plain = SearchPose(field, points, center, options);
  ASSERT_TRUE(plain.found);
  EXPECT_NEAR(plain.pose.x(), 4.0, 1e-9);  // Ties: lowest x.
  options.prior = SearchPrior{
      .pose = Pose2(5.8, 1.525, 0.0), .translation_weight = 0.01, .rotation_weight = 0.0};
  const CorrelativeMatch pulled = SearchPose(field, points, center, options);
  ASSERT_TRUE(pulled.found);
  EXPECT_NEAR(pulled.pose.x(), 5.8, 0.026);
  EXPECT_NEAR(pulled.pose.y(), 1.525, 1e-9);
  EXPECT_EQ(pulled.score, plain.score);
  EXPECT_NEAR(pulled.objective, pulled.score, 0.01 * 0.026);
}

TEST_F(CorrelativeSearchTest, SameInputSameOutput) {
  const Pose2 truth(2.5, 4.0, -1.0);
  const std::vector<Eigen::Vector2f> points = Scan(truth);
  const Pose2 center(3.1, 3.4, -0.5);
  const CorrelativeMatch a = SearchPose(field_, points, center);
  const CorrelativeMatch b = SearchPose(field_, points, center);
  ASSERT_TRUE(a.found);
  EXPECT_EQ(a.pose.x(), b.pose.x());
  EXPECT_EQ(a.pose.y(), b.pose.y());
  EXPECT_EQ(a.pose.theta(), b.pose.theta());
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.scored, b.scored);
  EXPECT_EQ(a.bounded, b.bounded);
}

TEST_F(CorrelativeSearchTest, NoPoseAboveMinScoreIsNotFound) {
  const Pose2 truth(3.0, 3.0, 0.3);
  const std::vector<Eigen::Vector2f> points = Scan(truth);
  const Pose2 center(3.2, 2.9, 0.35);
  CorrelativeSearchOptions options;
  options.linear_window = 0.5;
  options.angular_window = 0.2;
  const CorrelativeMatch best = SearchPose(field_, points, center, options);
  ASSERT_TRUE(best.found);
  options.min_score = std::min(1.0, best.score + 0.01);
  const CorrelativeMatch none = SearchPose(field_, points, center, options);
  EXPECT_FALSE(none.found);
  EXPECT_THAT(none.pose, IsNearly(center, 0.0));
  EXPECT_EQ(none.score, 0.0);
  // Points in an empty part of the plane match nothing.
  const std::vector<Eigen::Vector2f> nowhere = {{0.0f, 0.0f}, {0.3f, 0.1f}};
  EXPECT_FALSE(SearchPose(field_, nowhere, Pose2(50.0, 50.0, 0.0)).found);
  EXPECT_FALSE(SearchPose(field_, {}, center).found);
}

TEST(CorrelativeSearchOptionsTest, BadOptionsAreRejectedByName) {
  EXPECT_THAT(ValidateSearchOptions({}), IsOk());
  CorrelativeSearchOptions o;
  o.linear_window = -1.0;
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("linear_window")));
  o = {};
  o.angular_window = 4.0;
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("angular_window")));
  o = {};
  o.min_score = 1.5;
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("min_score")));
  o = {};
  o.max_points = -3;
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("max_points")));
  EXPECT_THAT(ValidateSearchExclusion({}), IsOk());
  SearchExclusion e;
  e.linear = -0.1;
  EXPECT_THAT(ValidateSearchExclusion(e),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("linear")));
  e = {};
  e.angular = std::nan("");
  EXPECT_THAT(ValidateSearchExclusion(e),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("angular")));
  e = {};
  e.poses = {Pose2(std::nan(""), 0.0, 0.0)};
  EXPECT_THAT(ValidateSearchExclusion(e),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("excluded pose")));
  o = {};
  o.angular_step = std::nan("");
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("angular_step")));

  o = {};
  o.angular_step_range = -1.0;
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("angular_step_range")));
  o = {};
  o.prior = SearchPrior{.pose = Pose2(), .translation_weight = -0.1};
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("prior.translation_weight")));
  o.prior = SearchPrior{.pose = Pose2(), .rotation_weight = std::nan("")};
  EXPECT_THAT(ValidateSearchOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("prior.rotation_weight")));

  SearchFieldOptions f;
  f.levels = 0;
  EXPECT_THAT(ValidateSearchFieldOptions(f),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("levels")));
  f = {};
  f.sigma = 0.0;
  EXPECT_THAT(ValidateSearchFieldOptions(f),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("sigma")));
}

TEST(CorrelativeSearchDeathTest, InvalidOptionsAbortWithTheReason) {
  const DistanceMap map = DistanceMap::ComputeExact(Room(), 0.3);
  SearchFieldOptions f;
  f.radius = 0.5;  // Beyond the distance map's 0.3 m.
  EXPECT_DEATH(SearchField::FromDistanceMap(map, f), "exceeds the distance map's radius");
  const SearchField field = SearchField::FromDistanceMap(map);
  CorrelativeSearchOptions o;
  o.min_score = -0.1;
  const std::vector<Eigen::Vector2f> points = {{1.0f, 0.0f}};
  EXPECT_DEATH(SearchPose(field, points, Pose2(), o), "min_score");
}

}  // namespace
}  // namespace cartomatic::mapping
