// Allocation cost (issue 4 §5; paper §V): MinPos decisions of 16 robots over
// about 100 frontiers on a 1-megapixel building, wavefronts included, against
// the greedy utility allocation (Burgard et al. 2005), and one full wavefront.
//
// The map: sim::GenerateBuilding's 14-room office (0.03 m, ~1 Mpx) made known
// everywhere except seeded random unknown patches (0.6-2 m), added until there
// are at least 100 frontiers; 16 robots on seeded random passable cells.
// Argument `subsample`: the map is first sub-sampled by that factor
// (SubSample, the paper's shared "sub-sampled map"), and the whole pipeline
// runs on the coarser grid.
// --check (the CTest smoke run), at subsample 4: every robot's MinPos decision
// from its stopped frontier wavefronts (the paper's) equals the one from the
// shared robot wavefronts (frontier, cost and rank), its own row of costs bit
// for bit; the pruned K-nearest-robots wave (minpos_ranks.h) gives the same
// decisions at subsamples 4 and 1; and the textbook Dijkstra's distances equal
// the wavefront's.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <queue>
#include <random>
#include <vector>

#include "robot/exploration/cost_matrix.h"
#include "robot/exploration/frontiers.h"
#include "robot/exploration/greedy_utility_allocator.h"
#include "robot/exploration/minpos_allocator.h"
#include "robot/exploration/minpos_ranks.h"
#include "robot/sim/building_generator.h"
#include "shared/core/map_tiles.h"
#include "shared/core/wavefront.h"
#include "shared/mapping/grid_tiles.h"
#include "tests/bench/bench_main.h"

namespace cartomatic::bench {
namespace {

using exploration::CostMatrix;
using exploration::Frontier;

constexpr int kRobots = 16;
constexpr int kMinFrontiers = 100;

struct Scene {
  exploration::ExplorationMap map;
  std::vector<CellIndex> robots;
  std::vector<Frontier> frontiers;
};

Grid2D<uint8_t> PartiallyExplored() {
  Grid2D<uint8_t> g = sim::GenerateBuilding(sim::BuildingOptions{}).occupancy;
  const Grid2D<uint8_t> truth = g;
  std::mt19937 rng(4);
  const double res = g.limits().resolution();
  std::uniform_int_distribution<int> size(static_cast<int>(0.6 / res), static_cast<int>(2.0 / res));
  for (int patches = 0;; ++patches) {
    if (patches % 10 == 0) {
      const exploration::ExplorationMap map = exploration::BuildExplorationMap(g);
      if (exploration::DetectFrontiers(map, {}).size() >= kMinFrontiers) break;
    }
    const CellIndex c(static_cast<int>(rng() % g.width()), static_cast<int>(rng() % g.height()));
    if (truth.at(c) != 0) continue;
    const int w = size(rng), h = size(rng);
    for (int j = std::max(0, c.y() - h / 2); j < std::min(g.height(), c.y() + h / 2); ++j) {
      for (int i = std::max(0, c.x() - w / 2); i < std::min(g.width(), c.x() + w / 2); ++i) {
        g.at(i, j) = kUnknownCell;
      }
    }
  }
  return g;
}

const Scene& GetScene(int subsample) {
  static std::map<int, Scene> scenes;
  auto it = scenes.find(subsample);
  if (it != scenes.end()) return it->second;
  static const Grid2D<uint8_t> fine = PartiallyExplored();
  Scene s;
  s.map = exploration::BuildExplorationMap(mapping::SubSample(fine, subsample));
  // Seeded world positions on the fine map, snapped to the coarse grid (one
  // with no passable coarse cell within 2 cells is skipped).
  std::mt19937 rng(16);
  const MapLimits& fl = fine.limits();
  const exploration::ExplorationMap fine_map = exploration::BuildExplorationMap(fine);
  while (static_cast<int>(s.robots.size()) < kRobots) {
    const CellIndex c(static_cast<int>(rng() % fl.width()), static_cast<int>(rng() % fl.height()));
    if (!fine_map.passable.at(c)) continue;
    const std::optional<CellIndex> coarse = exploration::NearestPassable(
        s.map.passable, s.map.passable.limits().WorldToCell(fl.CellCenter(c)), 2);
    if (coarse) s.robots.push_back(*coarse);
  }
  s.frontiers = exploration::DetectFrontiers(s.map, s.robots);
  return scenes.emplace(subsample, std::move(s)).first->second;
}

void Describe(benchmark::State& state, const Scene& s) {
  state.counters["cells"] = static_cast<double>(s.map.passable.limits().num_cells());
  state.counters["frontiers"] = static_cast<double>(s.frontiers.size());
  state.counters["robots"] = static_cast<double>(s.robots.size());
}

// One full wavefront from a robot over the whole building (bucket queue).
void BM_WavefrontFull(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  int64_t settled = 0;
  for (auto _ : state) {
    const Wavefront wf = Wavefront::Propagate(s.map.passable, std::span(s.robots).first(1));
    settled = wf.settled_cells();
    benchmark::DoNotOptimize(wf.distances().data().data());
  }
  Describe(state, s);
  state.counters["settled"] = static_cast<double>(settled);
}

// The fixed cost of one Propagate (grid set-up and output, O(cells)): a wave
// stopped at its own source. Every stopped frontier wavefront pays it.
void BM_WavefrontFixedCost(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const Wavefront wf =
        Wavefront::Propagate(s.map.passable, std::span(s.robots).first(1), {}, s.robots[0]);
    benchmark::DoNotOptimize(wf.distances().data().data());
  }
  Describe(state, s);
}

// A textbook binary-heap Dijkstra (float keys) from `source`: distances in
// cells, kUnreached where not reached.
std::vector<float> BinaryHeapDistances(const Grid2D<uint8_t>& passable, const CellIndex& source) {
  const int w = passable.width(), h = passable.height();
  std::vector<float> dist(passable.data().size(), Wavefront::kUnreached);
  using Entry = std::pair<float, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  const int start = static_cast<int>(passable.limits().Index(source));
  dist[start] = 0.0f;
  heap.push({0.0f, start});
  while (!heap.empty()) {
    const auto [d, p] = heap.top();
    heap.pop();
    if (d > dist[p]) continue;
    const int i = p % w, j = p / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int ni = i + dx, nj = j + dy;
        if ((dx == 0 && dy == 0) || ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
        if (!passable.at(ni, nj)) continue;
        const float nd = d + (dx != 0 && dy != 0 ? 1.41421356f : 1.0f);
        const int q = nj * w + ni;
        if (nd < dist[q]) {
          dist[q] = nd;
          heap.push({nd, q});
        }
      }
    }
  }
  return dist;
}

// The same with a textbook binary-heap Dijkstra, for comparison.
void BM_WavefrontBinaryHeap(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const std::vector<float> dist = BinaryHeapDistances(s.map.passable, s.robots[0]);
    benchmark::DoNotOptimize(dist.data());
  }
  Describe(state, s);
}

void BM_DetectFrontiers(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const std::vector<Frontier> f = exploration::DetectFrontiers(s.map, s.robots);
    benchmark::DoNotOptimize(f.data());
  }
  Describe(state, s);
}

// The paper's method, decentralised: each of `deciders` robots propagates one
// wavefront per frontier stopped at itself (m wavefronts per decision).
void BM_MinPosFrontierWavefronts(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  const int deciders = static_cast<int>(state.range(1));
  for (auto _ : state) {
    for (int own = 0; own < deciders; ++own) {
      const CostMatrix c =
          exploration::CostsFromFrontierWavefronts(s.map.passable, s.robots, own, s.frontiers);
      benchmark::DoNotOptimize(exploration::AssignMinPos(c, own, s.frontiers));
    }
  }
  Describe(state, s);
  state.counters["deciders"] = deciders;
}

// Robot wavefronts, decentralised: each robot propagates all n robot
// wavefronts itself (n wavefronts per decision).
void BM_MinPosRobotWavefrontsEach(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    for (int own = 0; own < kRobots; ++own) {
      const CostMatrix c =
          exploration::CostsFromRobotWavefronts(s.map.passable, s.robots, s.frontiers);
      benchmark::DoNotOptimize(exploration::AssignMinPos(c, own, s.frontiers));
    }
  }
  Describe(state, s);
}

// Robot wavefronts once (n wavefronts), then all n robots' ranks from the
// shared matrix: "all 16 robots' ranks".
void BM_MinPosRobotWavefrontsShared(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const CostMatrix c =
        exploration::CostsFromRobotWavefronts(s.map.passable, s.robots, s.frontiers);
    for (int own = 0; own < kRobots; ++own) {
      benchmark::DoNotOptimize(exploration::AssignMinPos(c, own, s.frontiers));
    }
  }
  Describe(state, s);
}

// All 16 robots' decisions from the pruned K-nearest-robots wave
// (minpos_ranks.h), wavefronts included: the same decisions as the above.
void BM_MinPosPrunedWave(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  exploration::MinPosRanksResult r;
  for (auto _ : state) {
    r = exploration::AssignMinPosAll(s.map.passable, s.robots, s.frontiers);
    benchmark::DoNotOptimize(r.decisions.data());
  }
  Describe(state, s);
  state.counters["passes"] = r.passes;
  state.counters["labels"] = r.last_labels;
  state.counters["reference_robots"] = r.reference_robots;
  state.counters["settled"] = static_cast<double>(r.settled_labels);
}

// Only the ranks (Algorithm 1) of all 16 robots on a given matrix: O(n^2 m).
void BM_MinPosRanksOnly(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  const CostMatrix c = exploration::CostsFromRobotWavefronts(s.map.passable, s.robots, s.frontiers);
  for (auto _ : state) {
    for (int own = 0; own < kRobots; ++own) {
      benchmark::DoNotOptimize(exploration::AssignMinPos(c, own, s.frontiers));
    }
  }
  Describe(state, s);
}

// Greedy utility for all 16 robots on the same shared matrix (each robot runs
// the team-wide greedy until it is assigned): O(n^2 m) per decision.
void BM_GreedyRobotWavefrontsShared(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  const MapLimits& limits = s.map.passable.limits();
  for (auto _ : state) {
    const CostMatrix c =
        exploration::CostsFromRobotWavefronts(s.map.passable, s.robots, s.frontiers);
    for (int own = 0; own < kRobots; ++own) {
      benchmark::DoNotOptimize(exploration::AssignGreedyUtility(c, own, s.frontiers, limits, {}));
    }
  }
  Describe(state, s);
}

void BM_GreedyRanksOnly(benchmark::State& state) {
  const Scene& s = GetScene(static_cast<int>(state.range(0)));
  const MapLimits& limits = s.map.passable.limits();
  const CostMatrix c = exploration::CostsFromRobotWavefronts(s.map.passable, s.robots, s.frontiers);
  for (auto _ : state) {
    for (int own = 0; own < kRobots; ++own) {
      benchmark::DoNotOptimize(exploration::AssignGreedyUtility(c, own, s.frontiers, limits, {}));
    }
  }
  Describe(state, s);
}

CheckResult Check() {
  const Scene& s = GetScene(4);
  const Grid2D<uint8_t>& passable = s.map.passable;
  bool ok = true;
  const CostMatrix shared = exploration::CostsFromRobotWavefronts(passable, s.robots, s.frontiers);
  int same_decisions = 0;
  for (int own = 0; own < kRobots; ++own) {
    const CostMatrix stopped =
        exploration::CostsFromFrontierWavefronts(passable, s.robots, own, s.frontiers);
    for (int j = 0; j < stopped.frontiers(); ++j) {
      if (stopped.at(own, j) != shared.at(own, j)) {
        std::fprintf(stderr,
                     "minpos_bench: FAILED: robot %d, frontier %d: stopped frontier wavefront "
                     "cost %.6f m, robot wavefront %.6f m\n",
                     own, j, stopped.at(own, j), shared.at(own, j));
        ok = false;
        break;
      }
    }
    const Result<exploration::Assignment> a = exploration::AssignMinPos(stopped, own, s.frontiers);
    const Result<exploration::Assignment> b = exploration::AssignMinPos(shared, own, s.frontiers);
    if (a.ok() != b.ok() ||
        (a.ok() && (a->frontier != b->frontier || a->cost != b->cost || a->rank != b->rank))) {
      std::fprintf(stderr,
                   "minpos_bench: FAILED: robot %d: MinPos on its frontier wavefronts chose %d "
                   "(rank %d), on the robot wavefronts %d (rank %d)\n",
                   own, a.ok() ? a->frontier : -1, a.ok() ? a->rank : -1, b.ok() ? b->frontier : -1,
                   b.ok() ? b->rank : -1);
      ok = false;
    } else {
      ++same_decisions;
    }
  }
  // The pruned wave's decisions against the full matrix's, at both resolutions.
  for (const int sub : {4, 1}) {
    const Scene& t = GetScene(sub);
    const CostMatrix full =
        exploration::CostsFromRobotWavefronts(t.map.passable, t.robots, t.frontiers);
    const exploration::MinPosRanksResult pruned =
        exploration::AssignMinPosAll(t.map.passable, t.robots, t.frontiers);
    int same = 0;
    for (int own = 0; own < kRobots; ++own) {
      const Result<exploration::Assignment> a = exploration::AssignMinPos(full, own, t.frontiers);
      const Result<exploration::Assignment>& b = pruned.decisions[own];
      if (a.ok() == b.ok() &&
          (!a.ok() || (a->frontier == b->frontier && a->cost == b->cost && a->rank == b->rank))) {
        ++same;
      } else {
        std::fprintf(stderr,
                     "minpos_bench: FAILED: subsample %d, robot %d: full matrix chose %d (rank "
                     "%d), the pruned wave %d (rank %d)\n",
                     sub, own, a.ok() ? a->frontier : -1, a.ok() ? a->rank : -1,
                     b.ok() ? b->frontier : -1, b.ok() ? b->rank : -1);
        ok = false;
      }
    }
    std::printf(
        "check: subsample %d: %d of %d pruned-wave decisions equal the full matrix's (K = %d, "
        "%d passes, %d robots by the reference)\n",
        sub, same, kRobots, pruned.last_labels, pruned.passes, pruned.reference_robots);
  }
  // Dijkstra in cells against the wavefront in metres.
  const double res = passable.limits().resolution();
  const Wavefront wf = Wavefront::Propagate(passable, std::span(s.robots).first(1));
  const std::vector<float> heap = BinaryHeapDistances(passable, s.robots[0]);
  int64_t differ = 0, reached = 0;
  double worst = 0.0;
  for (size_t k = 0; k < heap.size(); ++k) {
    const CellIndex c = passable.limits().IndexToCell(static_cast<int64_t>(k));
    const float w = wf.Distance(c);
    if ((w == Wavefront::kUnreached) != (heap[k] == Wavefront::kUnreached)) {
      ++differ;
      continue;
    }
    if (w == Wavefront::kUnreached) continue;
    ++reached;
    const double d = std::abs(w / res - heap[k]);
    worst = std::max(worst, d);
    differ += d > 1e-3 * std::max(1.0f, heap[k]);
  }
  std::printf(
      "check: subsample 4, %d robots, %zu frontiers: %d of %d MinPos decisions the same both "
      "ways; Dijkstra vs wavefront: %lld of %lld reached cells differ (worst %.2g cells)\n",
      kRobots, s.frontiers.size(), same_decisions, kRobots, static_cast<long long>(differ),
      static_cast<long long>(reached), worst);
  if (differ > 0) {
    std::fprintf(stderr, "minpos_bench: FAILED: Dijkstra and the wavefront differ on %lld cells\n",
                 static_cast<long long>(differ));
    ok = false;
  }
  return ok ? CheckResult::kPassed : CheckResult::kFailed;
}

void Subsample(benchmark::internal::Benchmark* b) {
  b->ArgName("subsample")->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_WavefrontFull)->Apply(Subsample);
BENCHMARK(BM_WavefrontFixedCost)->Apply(Subsample);
BENCHMARK(BM_WavefrontBinaryHeap)->ArgName("subsample")->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectFrontiers)->Apply(Subsample);
BENCHMARK(BM_MinPosFrontierWavefronts)
    ->ArgNames({"subsample", "deciders"})
    ->Args({1, 1})
    ->Args({4, 1})
    ->Args({4, 16})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MinPosRobotWavefrontsEach)->Apply(Subsample);
BENCHMARK(BM_MinPosRobotWavefrontsShared)->Apply(Subsample);
BENCHMARK(BM_MinPosPrunedWave)->Apply(Subsample);
BENCHMARK(BM_MinPosRanksOnly)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GreedyRobotWavefrontsShared)->Apply(Subsample);
BENCHMARK(BM_GreedyRanksOnly)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  return cartomatic::bench::BenchmarkMain(argc, argv, cartomatic::bench::Check);
}
