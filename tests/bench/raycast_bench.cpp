// Ray casting throughput: full Hokuyo UTM-30LX scans (1081 beams over 270° in
// 0.25° steps, 30 m) in the hospital_section floor plan (0.04 m/cell) from
// random free poses (fixed seed), one thread.
//   BM_ScanCast           RayCaster::CastScan (clearance jumps + exact steps)
//   BM_ScanCastExact      RayCaster::CastExact per beam (plain exact traversal)
//   BM_ScanGridTraversal  first wall on TraverseGridSegment + IsWall: the
//                         original CastExact, for reference
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "shared/core/grid_traversal.h"
#include "shared/core/ray_casting.h"
#include "tests/bench/bench_data.h"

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

void BM_ScanCast(benchmark::State& state) {
  RunScans(state, [](const RayCaster& caster, const ScanPose& pose, std::vector<float>& ranges) {
    caster.CastScan(pose.origin, pose.start_angle, kIncrement, kMaxRange, ranges);
  });
}
BENCHMARK(BM_ScanCast);

void BM_ScanCastExact(benchmark::State& state) {
  RunScans(state, [](const RayCaster& caster, const ScanPose& pose, std::vector<float>& ranges) {
    for (int k = 0; k < kBeams; ++k) {
      ranges[k] = static_cast<float>(
          caster.CastExact(pose.origin, pose.start_angle + k * kIncrement, kMaxRange).range);
    }
  });
}
BENCHMARK(BM_ScanCastExact);

void BM_ScanGridTraversal(benchmark::State& state) {
  RunScans(state, [](const RayCaster& caster, const ScanPose& pose, std::vector<float>& ranges) {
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
  });
}
BENCHMARK(BM_ScanGridTraversal);

}  // namespace
}  // namespace cartomatic::bench

BENCHMARK_MAIN();
