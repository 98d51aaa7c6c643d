// Throughput of the correlative branch-and-bound search (Hess et al. 2016,
// §V; shared/mapping/correlative_search.h) on real scans against their maps:
//   - Intel (intel-corrected.log.gz): the map of the even keyframes inserted
//     at their corrected poses, searched for the odd ones (every 5th);
//   - MIT CSAIL (mit-csail.clf): the map Slam-O-matic builds of the whole log,
//     searched for every 25th scan at the pose Slam-O-matic gave it.
// Each search starts from the true pose moved by up to 1.2 m and 70°
// (deterministic), in a window of ±1.5 m and ±80°, on at most 200 points.
// Counters: lattice poses per second (the window's poses, what an exhaustive
// search would score), leaves scored exactly per second, inner-node bounds
// per second, and the pruning ratio (lattice poses per leaf scored).
// --check (the CTest smoke run): on both logs, the share of searches that end
// within 0.1 m and 2° of the truth (Check()), and branch and bound == the
// exhaustive lattice search on small windows, pose and score bit for bit.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "robot/slam/slam_o_matic.h"
#include "shared/io/carmen_log.h"
#include "shared/mapping/correlative_search.h"
#include "shared/mapping/scan_insertion.h"
#include "tests/bench/bench_data.h"
#include "tests/bench/bench_main.h"

namespace cartomatic::bench {
namespace {

struct Query {
  std::vector<Eigen::Vector2f> points;
  Pose2 truth;
  Pose2 center;
};

struct Fixture {
  std::string name;
  std::optional<mapping::SearchField> field;
  std::vector<Query> queries;
};

constexpr double kMaxOffsetXy = 1.2;                   // m, per axis, scaled to at most this norm.
constexpr double kMaxOffsetTheta = 70.0 * M_PI / 180;  // rad.

mapping::CorrelativeSearchOptions SearchOptions() {
  mapping::CorrelativeSearchOptions o;
  o.linear_window = 1.5;
  o.angular_window = DegToRad(80.0);
  o.max_points = 200;
  o.min_score = 0.3;
  return o;
}

// Offsets up to kMaxOffsetXy (norm) and kMaxOffsetTheta, the same every run.
Pose2 Offset(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector2d t(u(rng), u(rng));
  if (t.norm() > 1.0) t /= t.norm();
  return Pose2(kMaxOffsetXy * t, kMaxOffsetTheta * u(rng));
}

const Fixture* Intel() {
  static const std::optional<Fixture> fixture = []() -> std::optional<Fixture> {
    const std::optional<std::string> path = DataFile("slam/intel-corrected.log.gz");
    if (!path) return std::nullopt;
    const Result<io::CarmenLog> log = io::ReadCarmenLog(*path);
    if (!log.ok()) return std::nullopt;
    const slam::SlamOptions options;
    const slam::SlamOMatic thinning(options);  // Only for its ScanPoints().
    OccupancyGrid grid =
        OccupancyGrid::Covering(options.resolution, log->scans[0].pose.translation().array() - 2.0,
                                log->scans[0].pose.translation().array() + 2.0, options.occupancy);
    for (size_t k = 0; k < log->scans.size(); k += 2) {
      mapping::InsertScan(log->scans[k].pose, log->scans[k].laser, options.insertion, &grid);
    }
    Fixture f{"intel", mapping::SearchField::FromOccupancyGrid(grid), {}};
    std::mt19937_64 rng(7);
    for (size_t k = 1; k < log->scans.size(); k += 10) {
      const Pose2& truth = log->scans[k].pose;
      const Pose2 offset = Offset(rng);
      f.queries.push_back(
          {thinning.ScanPoints(log->scans[k].laser), truth,
           Pose2(truth.translation() + offset.translation(), truth.theta() + offset.theta())});
    }
    return f;
  }();
  return fixture ? &*fixture : nullptr;
}

const Fixture* Csail() {
  static const std::optional<Fixture> fixture = []() -> std::optional<Fixture> {
    const std::optional<std::string> path = DataFile("slam/mit-csail.clf");
    if (!path) return std::nullopt;
    const Result<io::CarmenLog> log = io::ReadCarmenLog(*path);
    if (!log.ok()) return std::nullopt;
    slam::SlamOMatic slam;
    std::vector<Pose2> poses;
    for (const io::LogScan& s : log->scans) poses.push_back(slam.AddScan(s.laser).pose);
    Fixture f{"csail", mapping::SearchField::FromOccupancyGrid(slam.grid()), {}};
    std::mt19937_64 rng(9);
    for (size_t k = 0; k < log->scans.size(); k += 25) {
      const Pose2 offset = Offset(rng);
      f.queries.push_back({slam.ScanPoints(log->scans[k].laser), poses[k],
                           Pose2(poses[k].translation() + offset.translation(),
                                 poses[k].theta() + offset.theta())});
    }
    return f;
  }();
  return fixture ? &*fixture : nullptr;
}

const Fixture* Get(int64_t which) { return which == 0 ? Intel() : Csail(); }

// --check thresholds. On 2026-12-20 (deterministic): see docs/benchmarks.md.
constexpr double kMinRecovered = 0.85;  // Share within 0.1 m and 2° of the truth.
constexpr double kRecoveredM = 0.1;
constexpr double kRecoveredRad = 2.0 * M_PI / 180;

CheckResult Check() {
  bool ok = true;
  for (int64_t which : {0, 1}) {
    const Fixture* f = Get(which);
    if (!f) {
      std::fprintf(stderr,
                   "correlative_search_bench: reference data slam/intel-corrected.log.gz or "
                   "slam/mit-csail.clf not found (set CARTOMATIC_DATA to ../shared/data)\n");
      return CheckResult::kSkipped;
    }
    const mapping::CorrelativeSearchOptions options = SearchOptions();
    int recovered = 0;
    int64_t scored = 0, lattice = 0;
    for (const Query& q : f->queries) {
      const mapping::CorrelativeMatch m =
          mapping::SearchPose(*f->field, q.points, q.center, options);
      recovered += m.found &&
                   (m.pose.translation() - q.truth.translation()).norm() <= kRecoveredM &&
                   std::abs(NormalizeAngle(m.pose.theta() - q.truth.theta())) <= kRecoveredRad;
      scored += m.scored;
      lattice += m.lattice;
    }
    const double share = double(recovered) / f->queries.size();
    std::printf("check: %s: %d of %zu searches within %.0f mm and %.0f deg (%.3f), pruning %.0f\n",
                f->name.c_str(), recovered, f->queries.size(), 1000 * kRecoveredM,
                RadToDeg(kRecoveredRad), share, double(lattice) / std::max<int64_t>(scored, 1));
    if (share < kMinRecovered) {
      std::fprintf(stderr, "correlative_search_bench: FAILED: %s: %.3f recovered < %.2f\n",
                   f->name.c_str(), share, kMinRecovered);
      ok = false;
    }
    // Exactness on real data: small windows, branch and bound vs every pose.
    mapping::CorrelativeSearchOptions small = options;
    small.linear_window = 0.3;
    small.angular_window = DegToRad(10.0);
    int differ = 0;
    for (size_t k = 0; k < f->queries.size(); k += 8) {
      const Query& q = f->queries[k];
      const Pose2 center(q.truth.x() + 0.12, q.truth.y() - 0.07, q.truth.theta() + 0.05);
      small.branch_and_bound = true;
      const mapping::CorrelativeMatch a = mapping::SearchPose(*f->field, q.points, center, small);
      small.branch_and_bound = false;
      const mapping::CorrelativeMatch b = mapping::SearchPose(*f->field, q.points, center, small);
      differ += a.found != b.found || a.pose.x() != b.pose.x() || a.pose.y() != b.pose.y() ||
                a.pose.theta() != b.pose.theta() || a.score != b.score;
    }
    if (differ > 0) {
      std::fprintf(stderr,
                   "correlative_search_bench: FAILED: %s: branch and bound differs from the "
                   "exhaustive search on %d windows\n",
                   f->name.c_str(), differ);
      ok = false;
    }
  }
  return ok ? CheckResult::kPassed : CheckResult::kFailed;
}

void Run(benchmark::State& state, const mapping::CorrelativeSearchOptions& options) {
  const Fixture* f = Get(state.range(0));
  if (!f) {
    state.SkipWithError("reference data missing (CARTOMATIC_DATA)");
    return;
  }
  size_t k = 0;
  int64_t scored = 0, bounded = 0, lattice = 0;
  for (auto _ : state) {
    const Query& q = f->queries[k++ % f->queries.size()];
    const mapping::CorrelativeMatch m = mapping::SearchPose(*f->field, q.points, q.center, options);
    scored += m.scored;
    bounded += m.bounded;
    lattice += m.lattice;
    benchmark::DoNotOptimize(m);
  }
  state.SetLabel(f->name);
  state.counters["searches/s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["lattice/s"] = benchmark::Counter(double(lattice), benchmark::Counter::kIsRate);
  state.counters["leaves/s"] = benchmark::Counter(double(scored), benchmark::Counter::kIsRate);
  state.counters["bounds/s"] = benchmark::Counter(double(bounded), benchmark::Counter::kIsRate);
  state.counters["pruning"] = double(lattice) / std::max<int64_t>(scored, 1);
  state.counters["lattice"] = double(lattice) / state.iterations();
}

// state.range(0): 0 Intel, 1 CSAIL. The window of the issue (±1.5 m, ±80°).
void BM_SearchPose(benchmark::State& state) { Run(state, SearchOptions()); }
BENCHMARK(BM_SearchPose)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A small window (±0.3 m, ±10°), branch and bound and every pose, for the speed-up.
void BM_SearchPoseSmall(benchmark::State& state) {
  mapping::CorrelativeSearchOptions o = SearchOptions();
  o.linear_window = 0.3;
  o.angular_window = DegToRad(10.0);
  o.branch_and_bound = state.range(1) != 0;
  Run(state, o);
}
BENCHMARK(BM_SearchPoseSmall)
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  return cartomatic::bench::BenchmarkMain(argc, argv, cartomatic::bench::Check);
}
