// Distance map upkeep: the exact full recompute (Felzenszwalb & Huttenlocher
// EDT, DistanceMap::ComputeExact) against the incremental look-up-table stamp
// of one scan's new obstacle cells (DistanceMap::AddObstacle, Slam-O-matic
// paper §II), on the hospital_section floor plan (1086 x 443) and on a
// synthetic 1000 x 1000 building, at 0.04 / 0.05 m per cell with a maximum
// distance of 0.3 / 0.5 m.
//
// Arguments: grid (0 = hospital_section, 1 = synthetic 1000 x 1000), res_mm,
// max_mm. The hospital plan keeps its cells at either resolution: the cost
// depends on the cell count and on the LUT radius max_mm / res_mm.
// --check (the CTest smoke run): in every configuration, the look-up-table
// stamps of the benchmark's 64 scans into an empty map equal the exact
// recompute of their cells clamped at the LUT radius (within 1e-5 m, as
// distance_map_test asserts).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "shared/core/distance_map.h"
#include "shared/core/ray_casting.h"
#include "tests/bench/bench_data.h"
#include "tests/bench/bench_main.h"

namespace cartomatic::bench {
namespace {

constexpr int kBeams = 1081;  // One Hokuyo UTM-30LX scan: one endpoint per beam.
constexpr double kIncrement = 0.25 * std::numbers::pi / 180.0;
constexpr double kMaxRange = 30.0;
constexpr int kScans = 64;

// A 1000 x 1000 building: 50-cell rooms with doors, a few diagonal walls and
// sparse clutter (fixed seed).
Grid2D<uint8_t> SyntheticBuilding(double resolution) {
  Grid2D<uint8_t> g(MapLimits(resolution, Eigen::Vector2d::Zero(), 1000, 1000), 0);
  std::mt19937 rng(1);
  for (int j = 0; j < 1000; ++j) {
    for (int i = 0; i < 1000; ++i) {
      const bool on_wall = i % 50 == 0 || j % 50 == 0;
      const bool in_door = (i % 50 > 20 && i % 50 < 30) || (j % 50 > 20 && j % 50 < 30);
      g.at(i, j) = (on_wall && !in_door) || rng() % 500 == 0;
    }
  }
  for (int k = 0; k < 20; ++k) {  // 8-connected diagonal walls.
    const int i0 = static_cast<int>(rng() % 900), j0 = static_cast<int>(rng() % 900);
    for (int s = 0; s < 100; ++s) g.at(i0 + s, j0 + (k % 2 ? s : 99 - s)) = 1;
  }
  return g;
}

std::optional<Grid2D<uint8_t>> Obstacles(int grid, double resolution) {
  if (grid == 1) return SyntheticBuilding(resolution);
  return LoadFloorPlan(kHospitalSection, resolution);
}

// The wall cells kScans scans from random free poses end on.
std::vector<std::vector<CellIndex>> ScanEndpoints(const Grid2D<uint8_t>& obstacles) {
  const RayCaster caster(obstacles);
  const MapLimits& l = obstacles.limits();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(0.0, l.width() * l.resolution());
  std::uniform_real_distribution<double> uy(0.0, l.height() * l.resolution());
  std::uniform_real_distribution<double> ua(-std::numbers::pi, std::numbers::pi);
  std::vector<std::vector<CellIndex>> scans;
  while (scans.size() < kScans) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (caster.IsWall(l.WorldToCell(p))) continue;
    const double start = ua(rng);
    std::vector<CellIndex>& cells = scans.emplace_back();
    for (int k = 0; k < kBeams; ++k) {
      const RayHit h = caster.Cast(p, start + k * kIncrement, kMaxRange);
      // A beam with no return, or one that leaves the grid, stamps the
      // previous beam's cell again: every scan is exactly kBeams stamps.
      const bool stamp = h.hit && l.Contains(h.cell);
      cells.push_back(stamp ? h.cell : (cells.empty() ? CellIndex(1, 1) : cells.back()));
    }
  }
  return scans;
}

// The LUT radius of a DistanceMap (DistanceMap::Lut: the epsilon keeps
// 0.3 / 0.05 = 5.999... from losing the last ring).
int LutRadiusCells(double max_distance, double resolution) {
  return static_cast<int>(std::floor(max_distance / resolution + 1e-9));
}

CheckResult Check() {
  int64_t cells = 0, differ = 0;
  double worst = 0.0;
  int configurations = 0;
  for (int grid : {0, 1}) {
    for (int res_mm : {40, 50}) {
      for (int max_mm : {300, 500}) {
        const double res = res_mm * 1e-3, max_distance = max_mm * 1e-3;
        const std::optional<Grid2D<uint8_t>> obstacles = Obstacles(grid, res);
        if (!obstacles) {
          std::fprintf(stderr, "distance_map_bench: %s\n", kMissingData);
          return CheckResult::kSkipped;
        }
        DistanceMap incremental(obstacles->limits(), max_distance);
        Grid2D<uint8_t> stamped(obstacles->limits(), 0);
        for (const std::vector<CellIndex>& scan : ScanEndpoints(*obstacles)) {
          for (const CellIndex& c : scan) {
            incremental.AddObstacle(c);
            stamped.at(c) = 1;
          }
        }
        const DistanceMap exact = DistanceMap::ComputeExact(stamped, max_distance);
        // Beyond the LUT's radius a stamp leaves the maximum.
        const double lut_radius = LutRadiusCells(max_distance, res) * res + 1e-6;
        const std::vector<float>& a = incremental.distances().data();
        const std::vector<float>& b = exact.distances().data();
        for (size_t k = 0; k < a.size(); ++k) {
          const double expected = b[k] <= lut_radius ? b[k] : max_distance;
          const double d = std::abs(a[k] - expected);
          worst = std::max(worst, d);
          if (d > 1e-5 && differ++ < 3) {
            std::fprintf(stderr,
                         "distance_map_bench: FAILED: grid %d, res %d mm, max %d mm, cell %zu: "
                         "stamped %.6f m, exact %.6f m (clamped at the LUT radius: %.6f m)\n",
                         grid, res_mm, max_mm, k, a[k], b[k], expected);
          }
        }
        cells += static_cast<int64_t>(a.size());
        ++configurations;
      }
    }
  }
  std::printf(
      "check: %d configurations, %lld cells: LUT stamps of the scans != exact recompute on %lld "
      "(worst %.2g m)\n",
      configurations, static_cast<long long>(cells), static_cast<long long>(differ), worst);
  return differ == 0 ? CheckResult::kPassed : CheckResult::kFailed;
}

void BM_DistanceMapComputeExact(benchmark::State& state) {
  const double res = state.range(1) * 1e-3, max_distance = state.range(2) * 1e-3;
  const std::optional<Grid2D<uint8_t>> obstacles = Obstacles(static_cast<int>(state.range(0)), res);
  if (!obstacles) {
    state.SkipWithError(kMissingData);
    return;
  }
  for (auto _ : state) {
    DistanceMap map = DistanceMap::ComputeExact(*obstacles, max_distance);
    benchmark::DoNotOptimize(map.distances().data().data());
  }
  state.counters["cells/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * obstacles->limits().num_cells(),
                         benchmark::Counter::kIsRate);
}

void BM_DistanceMapAddScan(benchmark::State& state) {
  const double res = state.range(1) * 1e-3, max_distance = state.range(2) * 1e-3;
  const std::optional<Grid2D<uint8_t>> obstacles = Obstacles(static_cast<int>(state.range(0)), res);
  if (!obstacles) {
    state.SkipWithError(kMissingData);
    return;
  }
  const std::vector<std::vector<CellIndex>> scans = ScanEndpoints(*obstacles);
  DistanceMap map = DistanceMap::ComputeExact(*obstacles, max_distance);
  map.AddObstacle(scans[0][0]);  // Builds the LUT outside the timed loop.
  size_t next = 0;
  for (auto _ : state) {
    for (const CellIndex& c : scans[next++ % scans.size()]) map.AddObstacle(c);
    benchmark::DoNotOptimize(map.distances().data().data());
    benchmark::ClobberMemory();
  }
  state.counters["obstacles/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kBeams, benchmark::Counter::kIsRate);
  state.counters["lut_cells"] =
      static_cast<double>(DistanceLut(LutRadiusCells(max_distance, res)).entries().size());
}

void Configurations(benchmark::internal::Benchmark* b) {
  b->ArgNames({"grid", "res_mm", "max_mm"});
  for (int grid : {0, 1}) {
    for (int res_mm : {40, 50}) {
      for (int max_mm : {300, 500}) b->Args({grid, res_mm, max_mm});
    }
  }
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_DistanceMapComputeExact)->Apply(Configurations);
BENCHMARK(BM_DistanceMapAddScan)->Apply(Configurations);

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  return cartomatic::bench::BenchmarkMain(argc, argv, cartomatic::bench::Check);
}
