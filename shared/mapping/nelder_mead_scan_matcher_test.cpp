#include "shared/mapping/nelder_mead_scan_matcher.h"

#include <gmock/gmock.h>

#include <map>
#include <random>

#include "shared/mapping/mapping_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::mapping {
namespace {

using ::cartomatic::testing::IsNearly;
using testing::EndPoints;
using testing::PerfectScan;
using testing::Room;

// Obstacle mask of the cells holding the end points of scans from `poses`.
Grid2D<uint8_t> MapOfPoints(const MapLimits& limits, const std::vector<Pose2>& poses,
                            const RayCaster& caster) {
  Grid2D<uint8_t> mask(limits, 0);
  for (const Pose2& pose : poses) {
    for (const Eigen::Vector2f& p : EndPoints(PerfectScan(caster, pose, 0.0))) {
      const CellIndex c = limits.WorldToCell(pose * p.cast<double>());
      if (mask.Contains(c)) mask.at(c) = 1;
    }
  }
  return mask;
}

TEST(ScanMatcherTest, ZeroCostAtTruePoseOnPerfectMap) {
  const Grid2D<uint8_t> walls = Room();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  const Pose2 truth(3.0, 3.0, 0.3);
  const auto points = EndPoints(PerfectScan(caster, truth, 0.0));
  // End points lie on the boundary of wall cells, within half a cell of a centre.
  EXPECT_LT(MeanPointDistance(map, points, truth, 0.3), 0.03);
  EXPECT_GT(MeanPointDistance(map, points, Pose2(3.2, 3.0, 0.3), 0.3), 0.07);
}

TEST(ScanMatcherTest, CostIsTheMeanOfTruncatedInterpolatedDistances) {
  const Grid2D<uint8_t> walls = Room();
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.9f, 1.9f);
  std::vector<Eigen::Vector2f> points(101);
  for (Eigen::Vector2f& p : points) p = Eigen::Vector2f(u(rng), u(rng));
  const Pose2 pose(4.0, 3.0, 0.7);  // Every point well inside the grid.
  for (double truncation : {0.05, 0.3}) {
    double sum = 0.0;
    for (const Eigen::Vector2f& p : points) {
      sum += std::min(map.Interpolate(pose * p.cast<double>()), truncation);
    }
    for (CostKernel kernel : {CostKernel::kScalar, CostKernel::kAuto}) {
      EXPECT_NEAR(MeanPointDistance(map, points, pose, truncation, kernel), sum / points.size(),
                  1e-5);
    }
  }
}

TEST(ScanMatcherTest, CostKernelsAgreeBitForBit) {
  if (!IsCostKernelAvailable(CostKernel::kAvx2)) GTEST_SKIP() << "no AVX2 on this CPU";
  const Grid2D<uint8_t> walls = Room();
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  // Point counts that leave every size of partial last block; poses that put
  // points inside, on the border and outside the grid.
  for (int n = 0; n < 40; ++n) {
    std::vector<Eigen::Vector2f> points(n);
    for (Eigen::Vector2f& p : points) p = Eigen::Vector2f(u(rng), u(rng));
    for (const Pose2& pose : {Pose2(3.0, 3.0, 0.3), Pose2(0.2, 5.9, -2.0), Pose2(-3.0, 8.0, 1.0),
                              Pose2(7.97, 0.01, 3.1)}) {
      for (double truncation : {0.1, 0.3, 1.0}) {
        const double scalar = MeanPointDistance(map, points, pose, truncation, CostKernel::kScalar);
        EXPECT_EQ(MeanPointDistance(map, points, pose, truncation, CostKernel::kAvx2), scalar)
            << n << " points at " << pose.DebugString();
        EXPECT_EQ(MeanPointDistance(map, points, pose, truncation), scalar);
      }
    }
  }
}

TEST(ScanMatcherTest, RecoversPerturbationsOf30cmAnd10Degrees) {
  const Grid2D<uint8_t> walls = Room();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ScanMatcherOptions options;
  options.truncation = 0.5;
  options.restarts = 2;
  options.nelder_mead.max_iterations = 150;
  int recovered = 0;
  const int trials = 30;
  for (int k = 0; k < trials; ++k) {
    const Pose2 truth(2.5 + u(rng), 3.0 + u(rng), u(rng) * 3.0);
    const auto points = EndPoints(PerfectScan(caster, truth, 0.0));
    // The map is what the robot saw from nearby (as in SLAM): the cells of the
    // end points of two scans taken 10 cm around the truth.
    const DistanceMap map = DistanceMap::ComputeExact(
        MapOfPoints(walls.limits(),
                    {Pose2(truth.x() - 0.1, truth.y(), truth.theta() + 0.05),
                     Pose2(truth.x(), truth.y() + 0.1, truth.theta() - 0.05)},
                    caster),
        0.5);
    const Pose2 initial(truth.x() + 0.3 * (k % 2 ? 1 : -1), truth.y() + 0.3 * u(rng),
                        truth.theta() + DegToRad(10.0) * (k % 3 ? 1 : -1));
    const ScanMatchResult r = MatchScan(map, points, initial, options);
    const double dt = (r.pose.translation() - truth.translation()).norm();
    const double dr = std::abs(NormalizeAngle(r.pose.theta() - truth.theta()));
    // Rays end on the faces of wall cells, so the map's optimum may sit up to
    // half a cell diagonal (0.035 m) off the truth; the search itself must
    // find a pose at least as good as the truth.
    const double truth_score = MeanPointDistance(map, points, truth, options.truncation);
    if (dt < 0.036 && dr < DegToRad(0.5) && r.score <= truth_score + 1e-4) ++recovered;
    EXPECT_FALSE(r.low_confidence) << "trial " << k;
  }
  // Nelder–Mead is a local method: demand it recovers nearly all, not all.
  EXPECT_GE(recovered, trials - 2) << recovered << " of " << trials;
}

TEST(ScanMatcherTest, CoarseSearchEndsWhereTheSearchOverAllPointsEnds) {
  const Grid2D<uint8_t> walls = Room();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ScanMatcherOptions all_points;
  all_points.coarse_max_points = 0;
  const ScanMatcherOptions coarse;  // The default: a coarse subset of the points first.
  const int trials = 30;
  int as_good = 0, better = 0;
  for (int k = 0; k < trials; ++k) {
    const Pose2 truth(3.0 + u(rng), 3.0 + u(rng), u(rng) * 3.0);
    const auto points = EndPoints(PerfectScan(caster, truth, 0.0));
    ASSERT_GT(points.size(), 4 * static_cast<size_t>(coarse.coarse_max_points));  // Stride 5.
    const Pose2 initial(truth.x() + 0.05 * u(rng), truth.y() + 0.05 * u(rng),
                        truth.theta() + DegToRad(2.0) * u(rng));
    const ScanMatchResult a = MatchScan(map, points, initial, all_points);
    const ScanMatchResult c = MatchScan(map, points, initial, coarse);
    // The truth within the map's resolution (half a cell diagonal: the rays
    // end on cell faces), and the score is that of all the points.
    EXPECT_LT((c.pose.translation() - truth.translation()).norm(), 0.036) << "trial " << k;
    EXPECT_LT(std::abs(NormalizeAngle(c.pose.theta() - truth.theta())), DegToRad(0.5));
    EXPECT_NEAR(c.score, MeanPointDistance(map, points, c.pose, all_points.truncation), 1e-9);
    as_good += c.score <= a.score + 1e-3;
    better += c.score < a.score - 1e-3;
  }
  // Both are local searches that can stop in different shallow minima of the
  // flat bottom: demand nearly always as good, not always.
  EXPECT_GE(as_good, trials - 3) << as_good << " of " << trials << " (" << better << " better)";
}

TEST(ScanMatcherTest, FeaturelessCorridorIsLowConfidence) {
  // A 2 m wide corridor, 200 m long: longer than the 30 m range both ways.
  Grid2D<uint8_t> walls(MapLimits(0.05, Eigen::Vector2d::Zero(), 4000, 60), 0);
  for (int i = 0; i < walls.width(); ++i) walls.at(i, 10) = walls.at(i, 50) = 1;
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  const Pose2 truth(100.0, 1.5, 0.0);
  const auto points = EndPoints(PerfectScan(caster, truth, 0.0));
  const ScanMatchResult r = MatchScan(map, points, Pose2(100.2, 1.55, 0.02));
  EXPECT_TRUE(r.low_confidence);
  EXPECT_LT(r.translation_slope, 0.02);
  // Across the corridor and in heading it is still right.
  EXPECT_NEAR(r.pose.y(), truth.y(), 0.03);  // Half a cell: the rays end on cell faces.
  EXPECT_NEAR(r.pose.theta(), truth.theta(), DegToRad(0.5));
}

// Sub-cell points (rgbd11, docs/slam.md "Sub-cell hit points"): walls that lie
// off the cells' centres. Against cell centres the match is pulled by up to
// half a cell; against the hits' means it lands on the truth.
TEST(ScanMatcherTest, SubCellPointsRemoveTheCellCentrePull) {
  // A 4 x 3 m room whose walls are at x = 0.013, 4.031 and y = 0.022, 3.008:
  // none on a cell centre or boundary of the 0.05 m grid.
  const MapLimits limits(0.05, Eigen::Vector2d(-0.5, -0.5), 110, 90);
  std::vector<Eigen::Vector2d> hits;
  for (double s = 0.0; s <= 1.0; s += 0.0025) {
    hits.emplace_back(0.013, 0.022 + s * 2.986);
    hits.emplace_back(4.031, 0.022 + s * 2.986);
    hits.emplace_back(0.013 + s * 4.018, 0.022);
    hits.emplace_back(0.013 + s * 4.018, 3.008);
  }
  Grid2D<uint8_t> mask(limits, 0);
  std::map<std::pair<int, int>, CellHits> cells;
  for (const Eigen::Vector2d& h : hits) {
    const CellIndex c = limits.WorldToCell(h);
    mask.at(c) = 1;
    cells[{c.x(), c.y()}].Add(h);
  }
  const DistanceMap centres = DistanceMap::ComputeExact(mask, 0.3);
  DistanceMap sub(limits, 0.3);
  sub.EnableSubCellPoints();
  for (const auto& [key, h] : cells) {
    sub.AddObstacle(CellIndex(key.first, key.second), h.Mean(), h.Normal());
  }
  // The scan from the truth: the hits seen from (1.3, 1.1, 0.2), every 3rd
  // (the four walls' hits alternate).
  const Pose2 truth(1.3, 1.1, 0.2);
  std::vector<Eigen::Vector2f> points;
  for (size_t k = 0; k < hits.size(); k += 3) {
    points.push_back((truth.inverse() * hits[k]).cast<float>());
  }
  ScanMatcherOptions options;
  const ScanMatchResult a = MatchScan(centres, points, truth, options);
  const ScanMatchResult b = MatchScan(sub, points, truth, options);
  const double a_err = (a.pose.translation() - truth.translation()).norm();
  const double b_err = (b.pose.translation() - truth.translation()).norm();
  EXPECT_GT(a_err, 0.008) << "the cell centres pull the pose (this room: about 1.5 cm)";
  EXPECT_LT(b_err, 0.002) << "cost at truth " << MeanPointDistance(sub, points, truth, 0.3)
                          << " at the match " << b.score << " pose " << b.pose.x() << " "
                          << b.pose.y() << " " << b.pose.theta();
  EXPECT_LT(std::abs(NormalizeAngle(b.pose.theta() - truth.theta())), 0.0005);
  // From a perturbed start too.
  const ScanMatchResult c = MatchScan(sub, points, Pose2(1.35, 1.06, 0.23), options);
  EXPECT_LT((c.pose.translation() - truth.translation()).norm(), 0.002);
}

TEST(ScanMatcherTest, SubCellKernelsAgreeBitForBit) {
  if (!IsCostKernelAvailable(CostKernel::kAvx2)) GTEST_SKIP() << "no AVX2 on this CPU";
  // The room's obstacle cells, each with a point off its centre and a normal
  // (every third without one: a corner's point), and cells far from any.
  const Grid2D<uint8_t> walls = Room();
  DistanceMap map(walls.limits(), 0.3);
  map.EnableSubCellPoints();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02), angle(-M_PI, M_PI);
  int k = 0;
  for (int j = 0; j < walls.limits().height(); ++j) {
    for (int i = 0; i < walls.limits().width(); ++i) {
      if (!walls.at(i, j)) continue;
      const CellIndex c(i, j);
      const Eigen::Vector2d point =
          walls.limits().CellCenter(c) + Eigen::Vector2d(jitter(rng), jitter(rng));
      const double a = angle(rng);
      map.AddObstacle(c, point,
                      k++ % 3 == 0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(cos(a), sin(a)));
    }
  }
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  int felt = 0;  // Calls where some point is within the truncation of a surface.
  for (int n = 0; n < 40; ++n) {
    std::vector<Eigen::Vector2f> points(n);
    for (Eigen::Vector2f& p : points) p = Eigen::Vector2f(u(rng), u(rng));
    for (const Pose2& pose : {Pose2(3.0, 3.0, 0.3), Pose2(0.2, 5.9, -2.0), Pose2(-3.0, 8.0, 1.0),
                              Pose2(7.97, 0.01, 3.1)}) {
      for (double truncation : {0.1, 0.3}) {
        const double scalar = MeanPointDistance(map, points, pose, truncation, CostKernel::kScalar);
        EXPECT_EQ(MeanPointDistance(map, points, pose, truncation, CostKernel::kAvx2), scalar)
            << n << " points at " << pose.DebugString();
        felt += scalar < truncation;
      }
    }
  }
  EXPECT_GT(felt, 100) << "the sums must not be all truncation";
}

TEST(ScanMatcherTest, NoPointsIsLowConfidenceAndKeepsInitial) {
  const DistanceMap map(MapLimits(0.05, Eigen::Vector2d::Zero(), 10, 10), 0.3);
  const ScanMatchResult r = MatchScan(map, {}, Pose2(1, 2, 3));
  EXPECT_TRUE(r.low_confidence);
  EXPECT_THAT(r.pose, IsNearly(Pose2(1, 2, 3), 1e-12));
}

}  // namespace
}  // namespace cartomatic::mapping
