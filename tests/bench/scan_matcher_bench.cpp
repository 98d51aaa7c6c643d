// Matcher throughput (issue 3 target: >= 8,000 matched scans/s on one core):
// Slam-O-matic's Nelder–Mead match (paper §II, Eq. 1) of simulated UTM-30LX
// scans (1081 beams, 1 cm range noise) in hospital_section against the
// floor plan's distance map, from predictions off by up to 5 cm and 1°
// (a constant-velocity prediction at 40 Hz is typically closer).
#include <benchmark/benchmark.h>

#include <random>

#include "robot/slam/nelder_mead_scan_matcher.h"
#include "robot/slam/slam_o_matic.h"
#include "shared/core/ray_casting.h"
#include "tests/bench/bench_data.h"

namespace cartomatic::bench {
namespace {

struct Case {
  std::vector<Eigen::Vector2f> points;
  Pose2 truth;
  Pose2 initial;
};

// state.range(0): ScanMatcherOptions::coarse_max_points (-1: the default).
void BM_MatchScan(benchmark::State& state) {
  const std::optional<Grid2D<uint8_t>> walls = LoadFloorPlan("maps/hospital_section.png", 0.04);
  if (!walls) {
    state.SkipWithError("maps/hospital_section.png not found (set CARTOMATIC_DATA)");
    return;
  }
  const RayCaster caster{Grid2D<uint8_t>(*walls)};
  const slam::SlamOptions options;
  const DistanceMap map = DistanceMap::ComputeExact(*walls, options.distance_radius);
  const slam::SlamOMatic thinning(options);  // Only for its ScanPoints().
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ux(0.0, walls->limits().max().x());
  std::uniform_real_distribution<double> uy(0.0, walls->limits().max().y());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Case> cases;
  const DistanceMap clearance = DistanceMap::ComputeExact(*walls, 0.5);
  while (cases.size() < 256) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (clearance.At(walls->limits().WorldToCell(p)) < 0.4) continue;
    const Pose2 truth(p, u(rng) * M_PI);
    LaserScan scan;
    scan.angle_min = -0.75 * M_PI;
    scan.angle_increment = DegToRad(0.25);
    scan.range_min = 0.1;
    scan.range_max = 30.0;
    scan.ranges.resize(1081);
    for (int k = 0; k < 1081; ++k) {
      const RayHit h = caster.Cast(p, truth.theta() + scan.BeamAngle(k), scan.range_max);
      scan.ranges[k] = h.hit ? static_cast<float>(h.range + noise(rng)) : 30.0f;
    }
    const Pose2 initial(truth.x() + 0.05 * u(rng), truth.y() + 0.05 * u(rng),
                        truth.theta() + DegToRad(1.0) * u(rng));
    cases.push_back({thinning.ScanPoints(scan), truth, initial});
  }
  slam::ScanMatcherOptions matcher = options.matcher;
  if (state.range(0) >= 0) matcher.coarse_max_points = static_cast<int>(state.range(0));
  size_t k = 0;
  int64_t iterations = 0, evaluations = 0;
  double error = 0.0;
  for (auto _ : state) {
    const Case& c = cases[k++ % cases.size()];
    const slam::ScanMatchResult r = slam::MatchScan(map, c.points, c.initial, matcher);
    iterations += r.iterations;
    evaluations += r.evaluations;
    error += (r.pose.translation() - c.truth.translation()).norm();
    benchmark::DoNotOptimize(r);
  }
  state.counters["scans/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["iterations"] = double(iterations) / state.iterations();
  state.counters["evaluations"] = double(evaluations) / state.iterations();
  state.counters["mean_error_mm"] = 1000.0 * error / state.iterations();
  double points = 0;
  for (const Case& c : cases) points += c.points.size();
  state.counters["points"] = points / cases.size();
}
BENCHMARK(BM_MatchScan)->Arg(-1)->Unit(benchmark::kMicrosecond);
// Every Nelder–Mead run on every point (no coarse subset).
BENCHMARK(BM_MatchScan)->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cartomatic::bench

BENCHMARK_MAIN();
