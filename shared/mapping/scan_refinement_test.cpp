#include "shared/mapping/scan_refinement.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>

namespace cartomatic::mapping {
namespace {

struct Segment {
  Eigen::Vector2d a, b;
};

// An 8 x 6 m room with a pillar: every direction is constrained.
std::vector<Segment> Room() {
  auto box = [](double x0, double y0, double x1, double y1) {
    return std::vector<Segment>{
        {{x0, y0}, {x1, y0}}, {{x1, y0}, {x1, y1}}, {{x1, y1}, {x0, y1}}, {{x0, y1}, {x0, y0}}};
  };
  std::vector<Segment> s = box(0, 0, 8, 6);
  for (const Segment& p : box(5.0, 4.0, 5.4, 4.4)) s.push_back(p);
  return s;
}

// Exact end points (robot frame) of a 270° scan of 541 beams from `pose`.
std::vector<Eigen::Vector2f> Scan(const std::vector<Segment>& world, const Pose2& pose) {
  std::vector<Eigen::Vector2f> points;
  for (int k = 0; k < 541; ++k) {
    const double a = pose.theta() - 0.75 * std::numbers::pi + k * 1.5 * std::numbers::pi / 540;
    const Eigen::Vector2d d(std::cos(a), std::sin(a)), o = pose.translation();
    double best = 30.0;
    for (const Segment& s : world) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double u = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 0.05 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    if (best < 30.0) points.push_back((pose.inverse() * (o + best * d)).cast<float>());
  }
  return points;
}

LineMap MapOf(const std::vector<Segment>& world, const std::vector<Pose2>& poses,
              std::vector<std::vector<Eigen::Vector2f>>* storage) {
  std::vector<LineMap::Scan> scans;
  for (const Pose2& p : poses) storage->push_back(Scan(world, p));
  for (size_t k = 0; k < poses.size(); ++k) scans.push_back({poses[k], (*storage)[k]});
  return LineMap::Build(scans, {});
}

TEST(ScanRefinementTest, NormalsOfAStraightWallAreAcrossIt) {
  std::vector<Eigen::Vector2f> wall;
  for (int k = 0; k < 20; ++k) wall.emplace_back(1.0f + 0.03f * k, 2.0f);
  const std::vector<Eigen::Vector2f> n = ScanNormals(wall, {});
  for (const Eigen::Vector2f& v : n) {
    ASSERT_FALSE(std::isnan(v.x()));
    EXPECT_NEAR(std::abs(v.y()), 1.0, 1e-5);
  }
}

TEST(ScanRefinementTest, RecoversTheTruePoseBelowACell) {
  const std::vector<Segment> world = Room();
  std::vector<std::vector<Eigen::Vector2f>> storage;
  const LineMap map = MapOf(world, {Pose2(2.0, 2.0, 0.3), Pose2(6.0, 2.5, 2.0)}, &storage);
  EXPECT_GT(map.size(), 200);
  const Pose2 truth(3.5, 3.0, 1.0);
  const std::vector<Eigen::Vector2f> points = Scan(world, truth);
  const RefineResult r = RefinePose(map, points, Pose2(3.53, 2.975, 1.0 + 0.015), {});
  ASSERT_TRUE(r.accepted);
  EXPECT_LT((r.pose.translation() - truth.translation()).norm(), 0.002);
  EXPECT_LT(std::abs(NormalizeAngle(r.pose.theta() - truth.theta())), 0.001);
  EXPECT_LT(r.rms, 0.005);
}

TEST(ScanRefinementTest, RefusesACorrectionBeyondTheCap) {
  const std::vector<Segment> world = Room();
  std::vector<std::vector<Eigen::Vector2f>> storage;
  const LineMap map = MapOf(world, {Pose2(2.0, 2.0, 0.3)}, &storage);
  const Pose2 start(3.55, 3.0, 1.0);
  RefineOptions o;
  o.max_translation = 0.02;
  const RefineResult r = RefinePose(map, Scan(world, Pose2(3.5, 3.0, 1.0)), start, o);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.pose.x(), start.x());
  EXPECT_EQ(r.pose.y(), start.y());
}

TEST(ScanRefinementTest, ACorridorKeepsItsUnconstrainedAxis) {
  const std::vector<Segment> corridor = {{{-50, 0}, {50, 0}}, {{-50, 2}, {50, 2}}};
  std::vector<std::vector<Eigen::Vector2f>> storage;
  const LineMap map = MapOf(corridor, {Pose2(0.0, 1.0, 0.0)}, &storage);
  const Pose2 start(0.3, 1.03, 0.0);
  const RefineResult r = RefinePose(map, Scan(corridor, Pose2(0.0, 1.0, 0.0)), start, {});
  ASSERT_TRUE(r.accepted);
  EXPECT_NEAR(r.pose.y(), 1.0, 0.002);  // Across the corridor: corrected.
  EXPECT_NEAR(r.pose.x(), 0.3, 0.01);   // Along it: no information, left alone.
}

TEST(ScanRefinementTest, NoMapNoCorrection) {
  const LineMap empty = LineMap::Build({}, {});
  const std::vector<Eigen::Vector2f> points(100, Eigen::Vector2f(1.0f, 0.0f));
  const RefineResult r = RefinePose(empty, points, Pose2(1, 2, 3), {});
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.correspondences, 0);
}

TEST(ScanRefinementTest, BadOptionsNameTheField) {
  RefineOptions o;
  o.cauchy_scale = 0.0;
  EXPECT_THAT(ValidateRefineOptions(o).ToString(), ::testing::HasSubstr("refine.cauchy_scale"));
  LineMapOptions m;
  m.min_coherence = 2.0;
  EXPECT_THAT(ValidateLineMapOptions(m).ToString(), ::testing::HasSubstr("line_map.min_coherence"));
}

}  // namespace
}  // namespace cartomatic::mapping
