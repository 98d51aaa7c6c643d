// Ray casting throughput: full Hokuyo UTM-30LX scans (1081 beams over 270° in
// 0.25° steps, 30 m) in the hospital_section floor plan (0.04 m/cell) from
// random free poses (fixed seed), one thread.
//   BM_ScanCast           RayCaster::CastScan (clearance jumps + exact steps)
//   BM_ScanCastExact      RayCaster::CastExact per beam (plain exact traversal)
//   BM_ScanGridTraversal  first wall on TraverseGridSegment + IsWall: the
//                         original CastExact, for reference
// --check (the CTest smoke run): on every one of those poses, CastScan's ranges
// equal CastExact's bit for bit, and the grid traversal's within 1e-5 m.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "shared/core/grid_traversal.h"
#include "shared/core/ray_casting.h"
#include "tests/bench/bench_data.h"
#include "tests/bench/bench_main.h"

namespace cartomatic::bench {
namespace {

constexpr int kBeams = 1081;
constexpr double kIncrement = 0.25 * std::numbers::pi / 180.0;
constexpr double kFov = 270.0 * std::numbers::pi / 180.0;
constexpr double kMaxRange = 30.0;
constexpr int kPoses = 1024;

struct ScanPose {
  Eigen::Vector2d origin;
  double start_angle;  // World angle of beam 0.
};

struct Fixture {
  RayCaster caster;
  std::vector<ScanPose> poses;
};

// Loaded once; nullptr when the data is missing.
const Fixture* Hospital() {
  static const std::optional<Fixture> fixture = []() -> std::optional<Fixture> {
    std::optional<Grid2D<uint8_t>> walls = LoadFloorPlan(kHospitalSection, 0.04);
    if (!walls) return std::nullopt;
    Fixture f{RayCaster(std::move(*walls)), {}};
    const MapLimits& l = f.caster.walls().limits();
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> ux(0.0, l.width() * l.resolution());
    std::uniform_real_distribution<double> uy(0.0, l.height() * l.resolution());
    std::uniform_real_distribution<double> ua(-std::numbers::pi, std::numbers::pi);
    while (f.poses.size() < kPoses) {
      const Eigen::Vector2d p(ux(rng), uy(rng));
      if (f.caster.IsWall(l.WorldToCell(p))) continue;
      f.poses.push_back({p, ua(rng) - kFov / 2});
    }
    return f;
  }();
  return fixture ? &*fixture : nullptr;
}

void SetScanCounters(benchmark::State& state) {
  state.counters["scans/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kBeams,
                                                benchmark::Counter::kIsRate);
}

// The three ways to cast a scan: timed below, compared by Check().
void CastFast(const RayCaster& caster, const ScanPose& pose, std::span<float> ranges) {
  caster.CastScan(pose.origin, pose.start_angle, kIncrement, kMaxRange, ranges);
}

void CastExactPerBeam(const RayCaster& caster, const ScanPose& pose, std::span<float> ranges) {
  for (int k = 0; k < kBeams; ++k) {
    ranges[k] = static_cast<float>(
        caster.CastExact(pose.origin, pose.start_angle + k * kIncrement, kMaxRange).range);
  }
}

void CastOnGridTraversal(const RayCaster& caster, const ScanPose& pose, std::span<float> ranges) {
  const MapLimits& l = caster.walls().limits();
  for (int k = 0; k < kBeams; ++k) {
    const double angle = pose.start_angle + k * kIncrement;
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    const Eigen::Vector2d g0 = l.WorldToGrid(pose.origin);
    double range = kMaxRange;
    TraverseWorldSegment(l, pose.origin, pose.origin + kMaxRange * dir, [&](const CellIndex& c) {
      if (!caster.IsWall(c)) return true;
      double t = 0.0;
      for (int a = 0; a < 2; ++a) {
        if (dir[a] == 0.0) continue;
        t = std::max(t, ((dir[a] > 0 ? c[a] : c[a] + 1.0) - g0[a]) / dir[a]);
      }
      range = std::min(kMaxRange, t * l.resolution());
      return false;
    });
    ranges[k] = static_cast<float>(range);
  }
}

CheckResult Check() {
  const Fixture* f = Hospital();
  if (!f) {
    std::fprintf(stderr, "raycast_bench: %s\n", kMissingData);
    return CheckResult::kSkipped;
  }
  std::vector<float> fast(kBeams), exact(kBeams), traversal(kBeams);
  int64_t differ = 0, off = 0, hits = 0;
  double worst = 0.0;
  for (size_t p = 0; p < f->poses.size(); ++p) {
    CastFast(f->caster, f->poses[p], fast);
    CastExactPerBeam(f->caster, f->poses[p], exact);
    CastOnGridTraversal(f->caster, f->poses[p], traversal);
    for (int k = 0; k < kBeams; ++k) {
      hits += exact[k] < kMaxRange;
      const double d = std::abs(static_cast<double>(traversal[k]) - exact[k]);
      worst = std::max(worst, d);
      if (fast[k] != exact[k] && differ++ < 3) {
        std::fprintf(stderr,
                     "raycast_bench: FAILED: pose %zu beam %d: CastScan %.9g m, CastExact %.9g m\n",
                     p, k, fast[k], exact[k]);
      }
      if (d > 1e-5 && off++ < 3) {
        std::fprintf(
            stderr,
            "raycast_bench: FAILED: pose %zu beam %d: grid traversal %.9g m, CastExact %.9g m\n", p,
            k, traversal[k], exact[k]);
      }
    }
  }
  const int64_t beams = static_cast<int64_t>(f->poses.size()) * kBeams;
  std::printf(
      "check: %zu scans, %lld beams (%lld hits): CastScan != CastExact on %lld, grid traversal off "
      "by > 1e-5 m on %lld (worst %.2g m)\n",
      f->poses.size(), static_cast<long long>(beams), static_cast<long long>(hits),
      static_cast<long long>(differ), static_cast<long long>(off), worst);
  if (hits == 0) {
    std::fprintf(stderr, "raycast_bench: FAILED: no beam hit a wall: the fixture is broken\n");
    return CheckResult::kFailed;
  }
  return differ == 0 && off == 0 ? CheckResult::kPassed : CheckResult::kFailed;
}

template <typename CastBeam>
void RunScans(benchmark::State& state, CastBeam&& cast_beam) {
  const Fixture* f = Hospital();
  if (!f) {
    state.SkipWithError(kMissingData);
    return;
  }
  std::vector<float> ranges(kBeams);
  size_t next = 0;
  for (auto _ : state) {
    const ScanPose& pose = f->poses[next++ % f->poses.size()];
    cast_beam(f->caster, pose, ranges);
    benchmark::DoNotOptimize(ranges.data());
    benchmark::ClobberMemory();
  }
  SetScanCounters(state);
}

void BM_ScanCast(benchmark::State& state) { RunScans(state, CastFast); }
BENCHMARK(BM_ScanCast);

void BM_ScanCastExact(benchmark::State& state) { RunScans(state, CastExactPerBeam); }
BENCHMARK(BM_ScanCastExact);

void BM_ScanGridTraversal(benchmark::State& state) { RunScans(state, CastOnGridTraversal); }
BENCHMARK(BM_ScanGridTraversal);

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  return cartomatic::bench::BenchmarkMain(argc, argv, cartomatic::bench::Check);
}
