// Matcher throughput (issue 3 target: >= 8,000 matched scans/s on one core):
// Slam-O-matic's Nelder–Mead match (paper §II, Eq. 1) of simulated UTM-30LX
// scans (1081 beams, 1 cm range noise) in hospital_section against the
// floor plan's distance map, from predictions off by up to 5 cm and 1°
// (a constant-velocity prediction at 40 Hz is typically closer).
// --check (the CTest smoke run): the matched poses' error against the truth
// over the 256 cases, mean and count off by more than 0.1 m (Check()).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "robot/slam/slam_o_matic.h"
#include "shared/core/ray_casting.h"
#include "shared/mapping/nelder_mead_scan_matcher.h"
#include "tests/bench/bench_data.h"
#include "tests/bench/bench_main.h"

namespace cartomatic::bench {
namespace {

struct Case {
  std::vector<Eigen::Vector2f> points;
  Pose2 truth;
  Pose2 initial;
};

struct Fixture {
  slam::SlamOptions options;
  DistanceMap map;
  std::vector<Case> cases;
};

// Built once; nullptr when the data is missing.
const Fixture* Hospital() {
  static const std::optional<Fixture> fixture = []() -> std::optional<Fixture> {
    const std::optional<Grid2D<uint8_t>> walls = LoadFloorPlan(kHospitalSection, 0.04);
    if (!walls) return std::nullopt;
    const RayCaster caster{Grid2D<uint8_t>(*walls)};
    const slam::SlamOptions options;
    Fixture f{options, DistanceMap::ComputeExact(*walls, options.distance_radius), {}};
    const slam::SlamOMatic thinning(options);  // Only for its ScanPoints().
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> ux(0.0, walls->limits().max().x());
    std::uniform_real_distribution<double> uy(0.0, walls->limits().max().y());
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.01);
    const DistanceMap clearance = DistanceMap::ComputeExact(*walls, 0.5);
    while (f.cases.size() < 256) {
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
      f.cases.push_back({thinning.ScanPoints(scan), truth, initial});
    }
    return f;
  }();
  return fixture ? &*fixture : nullptr;
}

// The matcher of BM_MatchScan/coarse_max_points (-1: the default).
mapping::ScanMatcherOptions Matcher(const Fixture& f, int64_t coarse_max_points) {
  mapping::ScanMatcherOptions matcher = f.options.matcher;
  if (coarse_max_points >= 0) matcher.coarse_max_points = static_cast<int>(coarse_max_points);
  return matcher;
}

// --check thresholds, each run of BM_MatchScan over the 256 cases once. On
// 2026-12-20 (the matcher is deterministic): mean 24.1 / 24.2 mm (the
// predictions: 37.9 mm; median 21.5 mm), 2 / 1 scans off by more than 0.1 m.
constexpr double kMaxMeanErrorM = 0.030;
constexpr double kLostM = 0.1;
constexpr int kMaxLost = 4;

CheckResult Check() {
  const Fixture* f = Hospital();
  if (!f) {
    std::fprintf(stderr, "scan_matcher_bench: %s\n", kMissingData);
    return CheckResult::kSkipped;
  }
  bool ok = true;
  for (const int64_t coarse : {-1, 0}) {
    const mapping::ScanMatcherOptions matcher = Matcher(*f, coarse);
    double sum = 0.0, worst = 0.0, initial_sum = 0.0;
    int lost = 0;
    for (const Case& c : f->cases) {
      const mapping::ScanMatchResult r = mapping::MatchScan(f->map, c.points, c.initial, matcher);
      const double e = (r.pose.translation() - c.truth.translation()).norm();
      sum += e;
      worst = std::max(worst, e);
      lost += e > kLostM;
      initial_sum += (c.initial.translation() - c.truth.translation()).norm();
    }
    const double n = static_cast<double>(f->cases.size());
    std::printf(
        "check: BM_MatchScan/%lld: %zu scans, error %.1f mm mean (prediction %.1f mm), %.1f mm "
        "max, %d off by more than %.0f mm\n",
        static_cast<long long>(coarse), f->cases.size(), 1000 * sum / n, 1000 * initial_sum / n,
        1000 * worst, lost, 1000 * kLostM);
    if (sum / n > kMaxMeanErrorM) {
      std::fprintf(stderr,
                   "scan_matcher_bench: FAILED: BM_MatchScan/%lld: mean error %.1f mm > %.1f mm\n",
                   static_cast<long long>(coarse), 1000 * sum / n, 1000 * kMaxMeanErrorM);
      ok = false;
    }
    if (lost > kMaxLost) {
      std::fprintf(stderr,
                   "scan_matcher_bench: FAILED: BM_MatchScan/%lld: %d scans off by more than %.0f "
                   "mm > %d\n",
                   static_cast<long long>(coarse), lost, 1000 * kLostM, kMaxLost);
      ok = false;
    }
  }
  return ok ? CheckResult::kPassed : CheckResult::kFailed;
}

// state.range(0): ScanMatcherOptions::coarse_max_points (-1: the default).
void BM_MatchScan(benchmark::State& state) {
  const Fixture* f = Hospital();
  if (!f) {
    state.SkipWithError(kMissingData);
    return;
  }
  const DistanceMap& map = f->map;
  const std::vector<Case>& cases = f->cases;
  const mapping::ScanMatcherOptions matcher = Matcher(*f, state.range(0));
  size_t k = 0;
  int64_t iterations = 0, evaluations = 0;
  double error = 0.0;
  for (auto _ : state) {
    const Case& c = cases[k++ % cases.size()];
    const mapping::ScanMatchResult r = mapping::MatchScan(map, c.points, c.initial, matcher);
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

int main(int argc, char** argv) {
  return cartomatic::bench::BenchmarkMain(argc, argv, cartomatic::bench::Check);
}
