// LoopClosure on simulated drives: a loop around a block whose dead-reckoned
// estimate has drifted (the closure must be found and the drift removed), a
// corridor of identical doors seen with a short-range laser (no false closure
// may enter the graph), and repeatability (same keyframes, same closures).
#include "shared/mapping/loop_closure.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>
#include <random>

#include "shared/mapping/mapping_test_util.h"

namespace cartomatic::mapping {
namespace {

using testing::AddBox;
using testing::EmptyWorld;
using testing::EndPoints;
using testing::PerfectScan;

constexpr double kPi = std::numbers::pi;

// Truth poses along a polyline: steps of `step` m, turns in place in steps of
// at most 15° at each corner (as a front end inserts keyframes).
std::vector<Pose2> Drive(const std::vector<Eigen::Vector2d>& corners, double step) {
  std::vector<Pose2> poses;
  double heading = std::atan2(corners[1].y() - corners[0].y(), corners[1].x() - corners[0].x());
  for (size_t c = 0; c + 1 < corners.size(); ++c) {
    const Eigen::Vector2d d = corners[c + 1] - corners[c];
    const double target = std::atan2(d.y(), d.x());
    const double turn = std::remainder(target - heading, 2 * kPi);
    const int turn_steps = static_cast<int>(std::ceil(std::abs(turn) / (15.0 * kPi / 180) - 1e-9));
    for (int k = 1; k <= turn_steps; ++k) {
      poses.emplace_back(corners[c].x(), corners[c].y(), heading + turn * k / turn_steps);
    }
    heading = target;
    const int n = static_cast<int>(std::lround(d.norm() / step));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = corners[c] + d * (static_cast<double>(k) / n);
      poses.emplace_back(p.x(), p.y(), heading);
    }
  }
  return poses;
}

struct Drift {
  double heading_bias = 0.0;   // rad per step.
  double scale = 1.0;          // Measured / true step length.
  double xy_noise = 0.005;     // m per step.
  double theta_noise = 0.002;  // rad per step.
  // Steps from this index on use `late_scale` (wheel slip that changes).
  int late_from = 1 << 30;
  double late_scale = 1.0;
};

// The keyframes a drifting front end would hand over: scans from the truth
// (range noise 1 cm), poses dead-reckoned from perturbed relative motions.
std::vector<LoopClosureKeyframe> Keyframes(const Grid2D<uint8_t>& world,
                                           const std::vector<Pose2>& truth, const Drift& drift,
                                           double range_max, uint32_t seed) {
  const RayCaster caster(world);
  std::mt19937 rng(seed);
  std::normal_distribution<double> range_noise(0.0, 0.01), xy(0.0, drift.xy_noise),
      th(0.0, drift.theta_noise);
  std::vector<LoopClosureKeyframe> out;
  Pose2 estimate = truth[0];
  for (size_t k = 0; k < truth.size(); ++k) {
    if (k > 0) {
      const Pose2 d = Between(truth[k - 1], truth[k]);
      const double scale = static_cast<int>(k) >= drift.late_from ? drift.late_scale : drift.scale;
      estimate = estimate * Pose2(d.x() * scale + xy(rng), d.y() * scale + xy(rng),
                                  d.theta() + drift.heading_bias + th(rng));
    }
    LoopClosureKeyframe kf;
    kf.sequence = static_cast<int64_t>(k);
    kf.stamp = TimeFromSeconds(static_cast<double>(k));
    kf.pose = estimate;
    kf.scan = PerfectScan(caster, truth[k], static_cast<double>(k), 541, range_max);
    for (float& r : kf.scan.ranges) {
      if (r < range_max) r += static_cast<float>(range_noise(rng));
    }
    kf.points = EndPoints(kf.scan);
    out.push_back(std::move(kf));
  }
  return out;
}

double MaxError(const std::vector<Pose2>& truth, const std::vector<Pose2>& estimate) {
  double worst = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    worst = std::max(worst, (truth[k].translation() - estimate[k].translation()).norm());
  }
  return worst;
}

// Revisits: pairs of keyframes at least `gap` apart in sequence and within
// 1 m of each other in truth; the mean error of their relative pose (m).
double RevisitError(const std::vector<Pose2>& truth, const std::vector<Pose2>& estimate, int gap) {
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    for (size_t j = i + gap; j < truth.size(); ++j) {
      if ((truth[i].translation() - truth[j].translation()).norm() > 1.0) continue;
      const Pose2 off = Between(Between(truth[i], truth[j]), Between(estimate[i], estimate[j]));
      sum += off.translation().norm();
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

// Every closure edge of the graph agrees with the truth: none is false.
int FalseClosures(const LoopClosure& lc, const std::vector<Pose2>& truth) {
  int wrong = 0;
  for (const PoseGraphEdge& e : lc.graph().edges()) {
    if (e.kind == EdgeKind::kOdometry) continue;
    const Pose2 off = Between(Between(truth[e.from], truth[e.to]), e.measurement);
    if (off.translation().norm() > 0.15 || std::abs(off.theta()) > 0.05) ++wrong;
  }
  return wrong;
}

struct ClosureRun {
  std::vector<Pose2> before, after;
  LoopClosureStats stats;
  std::vector<PoseGraphEdge> edges;
  int false_closures = 0;
};

ClosureRun RunClosure(const std::vector<LoopClosureKeyframe>& keyframes,
                      const std::vector<Pose2>& truth, const LoopClosureOptions& options = {}) {
  LoopClosure lc(options);
  ClosureRun run;
  for (const LoopClosureKeyframe& kf : keyframes) {
    run.before.push_back(kf.pose);
    EXPECT_TRUE(lc.AddKeyframe(kf).ok());
  }
  lc.Optimize();
  for (int n = 0; n < lc.num_keyframes(); ++n) run.after.push_back(lc.pose(n));
  run.stats = lc.stats();
  run.edges = lc.graph().edges();
  run.false_closures = FalseClosures(lc, truth);
  return run;
}

// A 24 x 14 m block with a 3 m corridor around an inner block, furniture at
// irregular places so that every stretch is recognisable.
Grid2D<uint8_t> LoopWorld() {
  Grid2D<uint8_t> g = EmptyWorld(24.0, 14.0, 0.05);
  AddBox(g, 3.0, 3.0, 21.0, 11.0);
  AddBox(g, 4.2, 0.0, 4.6, 0.6);
  AddBox(g, 9.0, 2.5, 10.5, 3.0);
  AddBox(g, 15.5, 0.0, 15.8, 1.1);
  AddBox(g, 23.2, 5.0, 24.0, 5.3);
  AddBox(g, 21.0, 8.0, 21.6, 9.5);
  AddBox(g, 17.0, 13.3, 18.4, 14.0);
  AddBox(g, 11.0, 11.0, 11.3, 11.7);
  AddBox(g, 6.0, 13.0, 6.5, 14.0);
  AddBox(g, 0.0, 9.0, 0.7, 9.2);
  AddBox(g, 2.4, 4.0, 3.0, 5.5);
  return g;
}

std::vector<Pose2> LoopTruth() {
  // 1.3 laps of the corridor's centre line, anticlockwise.
  return Drive({{1.5, 1.5},
                {22.5, 1.5},
                {22.5, 12.5},
                {1.5, 12.5},
                {1.5, 1.5},
                {14.0, 1.5},
                {22.5, 1.5},
                {22.5, 6.0}},
               0.5);
}

TEST(LoopClosureTest, LoopDriveClosesAndRemovesTheDrift) {
  const std::vector<Pose2> truth = LoopTruth();
  const std::vector<LoopClosureKeyframe> keyframes =
      Keyframes(LoopWorld(), truth, {.heading_bias = 0.001, .scale = 1.01}, 30.0, 1);
  const ClosureRun run = RunClosure(keyframes, truth);
  const double before = MaxError(truth, run.before), after = MaxError(truth, run.after);
  const double revisit_before = RevisitError(truth, run.before, 60);
  const double revisit_after = RevisitError(truth, run.after, 60);
  std::printf(
      "loop drive: %zu keyframes, %d closures (%lld searches), max error %.3f -> %.3f m, "
      "revisits %.3f -> %.3f m\n",
      truth.size(), run.stats.closures, static_cast<long long>(run.stats.searches), before, after,
      revisit_before, revisit_after);
  ASSERT_GT(before, 1.0) << "the drift is too small for the test to prove anything";
  ASSERT_GT(revisit_before, 0.5);
  EXPECT_GE(run.stats.closures, 10);
  EXPECT_EQ(run.false_closures, 0);
  // The loop error is removed where the drive revisits; the stretch seen once
  // keeps what the odometry edges' spread of the correction leaves.
  EXPECT_LT(revisit_after, 0.05);
  EXPECT_LT(after, before / 4);
}

// With the built submaps' memory bounded to a few of them, the least recently
// searched are freed and built again when searched: the memory held stays
// within the bound and the loop still closes.
TEST(LoopClosureTest, BoundedSubmapMemoryStillCloses) {
  const std::vector<Pose2> truth = LoopTruth();
  const std::vector<LoopClosureKeyframe> keyframes =
      Keyframes(LoopWorld(), truth, {.heading_bias = 0.001, .scale = 1.01}, 30.0, 1);
  const ClosureRun unbounded = RunClosure(keyframes, truth);
  LoopClosureOptions tight;
  tight.max_built_submap_bytes = unbounded.stats.peak_built_submap_bytes / 4;
  const ClosureRun run = RunClosure(keyframes, truth, tight);
  std::printf(
      "bounded submaps: peak %lld -> %lld bytes (bound %lld), %lld builds, %lld releases, "
      "closures %d -> %d\n",
      static_cast<long long>(unbounded.stats.peak_built_submap_bytes),
      static_cast<long long>(run.stats.peak_built_submap_bytes),
      static_cast<long long>(tight.max_built_submap_bytes),
      static_cast<long long>(run.stats.submap_builds),
      static_cast<long long>(run.stats.submap_releases), unbounded.stats.closures,
      run.stats.closures);
  ASSERT_GT(unbounded.stats.peak_built_submap_bytes, 0);
  EXPECT_EQ(unbounded.stats.submap_releases, 0);
  EXPECT_GT(run.stats.submap_releases, 0);
  EXPECT_GT(run.stats.submap_builds, unbounded.stats.submap_builds);
  // At most the bound plus the one being searched (a single submap may exceed it).
  EXPECT_LE(run.stats.built_submap_bytes, tight.max_built_submap_bytes);
  EXPECT_LT(run.stats.peak_built_submap_bytes, unbounded.stats.peak_built_submap_bytes / 2);
  EXPECT_GT(run.stats.submap_cells, 0);
  EXPECT_GE(run.stats.closures, 10);
  EXPECT_EQ(run.false_closures, 0);
  EXPECT_LT(RevisitError(truth, run.after, 60), 0.05);
}

TEST(LoopClosureTest, RepeatableClosures) {
  const std::vector<Pose2> truth = LoopTruth();
  const std::vector<LoopClosureKeyframe> keyframes =
      Keyframes(LoopWorld(), truth, {.heading_bias = 0.001, .scale = 1.01}, 30.0, 2);
  const ClosureRun a = RunClosure(keyframes, truth), b = RunClosure(keyframes, truth);
  ASSERT_GT(a.stats.closures, 0);
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (size_t e = 0; e < a.edges.size(); ++e) {
    EXPECT_EQ(a.edges[e].from, b.edges[e].from);
    EXPECT_EQ(a.edges[e].to, b.edges[e].to);
    EXPECT_EQ(a.edges[e].measurement.x(), b.edges[e].measurement.x());
    EXPECT_EQ(a.edges[e].measurement.y(), b.edges[e].measurement.y());
    EXPECT_EQ(a.edges[e].measurement.theta(), b.edges[e].measurement.theta());
  }
  for (size_t n = 0; n < a.after.size(); ++n) {
    EXPECT_EQ(a.after[n].x(), b.after[n].x());
    EXPECT_EQ(a.after[n].y(), b.after[n].y());
    EXPECT_EQ(a.after[n].theta(), b.after[n].theta());
  }
  EXPECT_EQ(a.stats.searches, b.stats.searches);
}

// A 40 x 2.4 m corridor with an identical door recess every 3 m on both
// sides, seen with an 8 m laser: away from the end walls every stretch looks
// like the next. The robot goes down and back; on the way back its odometry
// under-reads by 5 %, so the estimate is up to 1.8 m off — the door period is
// 3 m and the search window wider than both.
TEST(LoopClosureTest, AmbiguousCorridorAddsNoFalseClosure) {
  Grid2D<uint8_t> world = EmptyWorld(40.0, 3.4, 0.05);
  AddBox(world, 0.0, 0.0, 40.0, 0.5);
  AddBox(world, 0.0, 2.9, 40.0, 3.4);
  // A door recess 1 m wide and 0.2 m deep every 3 m, on both sides.
  for (double x = 2.0; x < 39.0; x += 3.0) {
    const CellIndex a = world.limits().WorldToCell({x, 0.3});
    const CellIndex b = world.limits().WorldToCell({x + 1.0, 0.5});
    const CellIndex c = world.limits().WorldToCell({x, 2.9});
    const CellIndex d = world.limits().WorldToCell({x + 1.0, 3.1});
    for (int i = a.x(); i <= b.x(); ++i) {
      for (int j = a.y(); j <= b.y(); ++j) world.at(i, j) = 0;
      for (int j = c.y(); j <= d.y(); ++j) world.at(i, j) = 0;
    }
  }
  const std::vector<Pose2> truth = Drive({{1.5, 1.7}, {37.5, 1.7}, {1.5, 1.7}}, 0.5);
  const int turn_back = 72 + 12;  // Outbound steps and the 180° turn.
  const std::vector<LoopClosureKeyframe> keyframes =
      Keyframes(world, truth, {.late_from = turn_back, .late_scale = 0.95}, /*range_max=*/8.0, 3);
  const ClosureRun run = RunClosure(keyframes, truth);
  const double before = MaxError(truth, run.before), after = MaxError(truth, run.after);
  std::printf(
      "ambiguous corridor: %zu keyframes, %d closures (%d removed by residual, %lld searches), %d "
      "false, max "
      "error %.3f -> %.3f m\n",
      truth.size(), run.stats.closures, run.stats.rejected_residual,
      static_cast<long long>(run.stats.searches), run.false_closures, before, after);
  ASSERT_GT(before, 1.5) << "the estimate must be off by more than half a door period";
  ASSERT_GT(run.stats.searches, 50);
  // Seeds 3-9 (2026-12-20): 1-3 closures were removed by their residual after a
  // solve; no false one stayed.
  EXPECT_EQ(run.false_closures, 0);
  EXPECT_LE(after, before + 0.05) << "the map was bent";
}

}  // namespace
}  // namespace cartomatic::mapping
