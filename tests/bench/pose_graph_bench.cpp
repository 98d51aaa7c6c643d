// Solver throughput (issue 13): sparse pose adjustment (shared/mapping/
// pose_graph.h; Konolige et al., IROS 2010) on
//   - a Manhattan-world graph like Olson's M3500 (Olson et al., ICRA 2006):
//     3500 poses of a random walk of 1 m steps on a grid, 90° turns, a
//     closure to an earlier pose at the same grid point (about 2000, as
//     M3500's 1953), noise 0.05 m / 0.01 rad on every edge, solved from the
//     dead-reckoned poses. Generated from a seed (the published file is not
//     in the reference data);
//   - the CSAIL graph `cartomatic slam` writes (pose_graph.g2o), when
//     --g2o=PATH is given (not in the smoke run: it is an output, not data).
// Reported per solve: nodes, edges, iterations, ms.
// --check (the CTest smoke run): the M3500-like graph solved from dead
// reckoning ends within 0.35 m RMSE of the truth with the default options,
// 0.15 m without the robust loss, and its cost per edge below 2
// (at the optimum of a Gaussian graph the expected chi² per edge is 3 (1 -
// 3 nodes / 3 edges), about 1.1 here; the robust loss only lowers it).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "shared/io/pose_graph_io.h"
#include "shared/mapping/pose_graph.h"
#include "tests/bench/bench_main.h"

namespace cartomatic::bench {
namespace {

struct Synthetic {
  mapping::PoseGraph graph;  // At the dead-reckoned poses.
  std::vector<Pose2> truth;
};

Eigen::Matrix3d Information(double sigma_xy, double sigma_theta) {
  return Eigen::Vector3d(1 / (sigma_xy * sigma_xy), 1 / (sigma_xy * sigma_xy),
                         1 / (sigma_theta * sigma_theta))
      .asDiagonal();
}

// A random walk on the integer grid [-half, half]^2: each step 1 m forward,
// turning ±90° with probability 0.3 (always at the border); a closure to the
// most recent earlier visit of the same grid point, with probability 0.5.
Synthetic Manhattan(int poses, int half, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> xy(0.0, 0.05), th(0.0, 0.01);
  const Eigen::Matrix3d info = Information(0.05, 0.01);
  Synthetic s;
  int x = 0, y = 0, dir = 0;  // dir: 0 +x, 1 +y, 2 -x, 3 -y.
  std::map<std::pair<int, int>, int> last_visit;
  auto noisy = [&](const Pose2& d) {
    return Pose2(d.x() + xy(rng), d.y() + xy(rng), d.theta() + th(rng));
  };
  Pose2 chained;
  for (int k = 0; k < poses; ++k) {
    const Pose2 truth(x, y, dir * std::numbers::pi / 2);
    if (k == 0) {
      s.graph.AddNode(truth, /*fixed=*/true);
      chained = truth;
    } else {
      const Pose2 z = noisy(Between(s.truth.back(), truth));
      chained = chained * z;
      s.graph.AddNode(chained);
      mapping::PoseGraphEdge e;
      e.from = k - 1;
      e.to = k;
      e.measurement = z;
      e.information = info;
      (void)s.graph.AddEdge(e);
      const auto seen = last_visit.find({x, y});
      if (seen != last_visit.end() && seen->second < k - 1 && u(rng) < 0.5) {
        mapping::PoseGraphEdge c;
        c.from = seen->second;
        c.to = k;
        c.measurement = noisy(Between(s.truth[seen->second], truth));
        c.information = info;
        c.kind = mapping::EdgeKind::kLoopClosure;
        c.robust = true;
        (void)s.graph.AddEdge(c);
      }
    }
    s.truth.push_back(truth);
    last_visit[{x, y}] = k;
    // The next step: turn, then stay inside the grid.
    if (u(rng) < 0.3) dir = (dir + (u(rng) < 0.5 ? 1 : 3)) % 4;
    for (int tries = 0; tries < 4; ++tries) {
      const int nx = x + (dir == 0) - (dir == 2), ny = y + (dir == 1) - (dir == 3);
      if (std::abs(nx) <= half && std::abs(ny) <= half) break;
      dir = (dir + 1) % 4;
    }
    x += (dir == 0) - (dir == 2);
    y += (dir == 1) - (dir == 3);
  }
  return s;
}

const Synthetic& M3500Like() {
  static const Synthetic s = Manhattan(3500, 12, 3500);
  return s;
}

int CountClosures(const mapping::PoseGraph& g) {
  int n = 0;
  for (const auto& e : g.edges()) n += e.kind != mapping::EdgeKind::kOdometry;
  return n;
}

double Rmse(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  double sum = 0.0;
  for (size_t k = 0; k < a.size(); ++k)
    sum += (a[k].translation() - b[k].translation()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

std::optional<std::string> g_g2o_path;

CheckResult Check() {
  const Synthetic& s = M3500Like();
  mapping::PoseGraph g = s.graph;
  const double before = Rmse(g.poses(), s.truth);
  const mapping::PoseGraphSummary r = g.Optimize();
  const double after = Rmse(g.poses(), s.truth);
  const double per_edge = r.final_cost / r.edges;
  std::printf(
      "M3500-like: %d nodes, %d edges (%d closures); RMSE %.3f -> %.4f m, cost per edge %.3f, %d "
      "iterations, %.1f ms\n",
      r.nodes, r.edges, CountClosures(g), before, after, per_edge, r.iterations, r.seconds * 1e3);
  double plain = 1e9;
  for (const auto& [name, loss, graduated, scale] :
       {std::tuple{"no robust loss", mapping::RobustLoss::kNone, false, 1.0},
        std::tuple{"Cauchy scale 3, graduated", mapping::RobustLoss::kCauchy, true, 3.0}}) {
    mapping::PoseGraph h = s.graph;
    mapping::PoseGraphOptions o;
    o.loss = loss;
    o.graduated = graduated;
    o.loss_scale = scale;
    o.max_iterations = 100;
    const mapping::PoseGraphSummary q = h.Optimize(o);
    const double rmse = Rmse(h.poses(), s.truth);
    std::printf("  %s: RMSE %.4f m, cost per edge %.3f, %d iterations, %.1f ms\n", name, rmse,
                q.final_cost / q.edges, q.iterations, q.seconds * 1e3);
    if (loss == mapping::RobustLoss::kNone) plain = rmse;
  }
  // 2026-12-20: default 0.276 m (Cauchy at scale 1 down-weights true closures
  // at their nominal noise; docs/benchmarks.md), plain least squares 0.116 m.
  if (!(before > 1.0) || after > 0.35 || plain > 0.15 || per_edge > 2.0) {
    std::printf(
        "FAILED: want, from a dead reckoning > 1 m off, RMSE <= 0.35 m (defaults) and <= 0.15 m "
        "(no robust loss), cost per edge <= 2\n");
    return CheckResult::kFailed;
  }
  return CheckResult::kPassed;
}

void SolveBench(benchmark::State& state, const mapping::PoseGraph& start) {
  mapping::PoseGraphSummary last;
  for (auto _ : state) {
    state.PauseTiming();
    mapping::PoseGraph g = start;
    state.ResumeTiming();
    last = g.Optimize();
    benchmark::DoNotOptimize(last);
  }
  state.counters["nodes"] = last.nodes;
  state.counters["edges"] = last.edges;
  state.counters["iterations"] = last.iterations;
  state.counters["ms_per_iteration"] = last.seconds * 1e3 / std::max(1, last.iterations);
}

void BM_M3500LikeFromDeadReckoning(benchmark::State& state) {
  SolveBench(state, M3500Like().graph);
}
BENCHMARK(BM_M3500LikeFromDeadReckoning)->Unit(benchmark::kMillisecond);

// Solved once more from its solution: the cost of an incremental solve whose
// graph barely changed (one new closure).
void BM_M3500LikeFromSolution(benchmark::State& state) {
  static const mapping::PoseGraph solved = [] {
    mapping::PoseGraph g = M3500Like().graph;
    g.Optimize();
    return g;
  }();
  SolveBench(state, solved);
}
BENCHMARK(BM_M3500LikeFromSolution)->Unit(benchmark::kMillisecond);

void BM_CsailG2o(benchmark::State& state) {
  static const std::optional<mapping::PoseGraph> graph = []() -> std::optional<mapping::PoseGraph> {
    if (!g_g2o_path) return std::nullopt;
    Result<mapping::PoseGraph> g = io::ReadG2o(*g_g2o_path);
    if (!g.ok()) {
      std::fprintf(stderr, "%s\n", g.status().ToString().c_str());
      return std::nullopt;
    }
    return *g;
  }();
  if (!graph) {
    state.SkipWithError("no --g2o=PATH (cartomatic slam's pose_graph.g2o)");
    return;
  }
  SolveBench(state, *graph);
}
BENCHMARK(BM_CsailG2o)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--g2o=", 6) == 0) {
      cartomatic::bench::g_g2o_path = argv[i] + 6;
    } else {
      argv[kept++] = argv[i];
    }
  }
  return cartomatic::bench::BenchmarkMain(kept, argv, cartomatic::bench::Check);
}
