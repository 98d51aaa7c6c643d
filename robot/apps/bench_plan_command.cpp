// `cartomatic bench-plan [--map MAP.yaml] --points 500 --seed S [--json]`: the
// paper's planning benchmark (§VI): random free points, a trajectory through
// them in order, mean time per segment with no heuristic, the Euclidean one
// and the wavefront one (the wavefront's own time shown apart). Without --map
// the 14-room ~1 Mpx office of sim::GenerateBuilding is used. With --check the
// command fails (exit 1) unless every segment of every heuristic found a path:
// the points are seeded, so that is a fixed count (the CTest smoke run gives
// budgets no loaded machine reaches, so that the check is not a timing one).
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "robot/apps/commands.h"
#include "robot/apps/map_loading.h"
#include "robot/planning/lattice_planner.h"
#include "robot/sim/building_generator.h"
#include "shared/core/wavefront.h"

namespace cartomatic::apps {
namespace {

// The paper's figures (1.6 GHz Atom Z530), ms per segment.
struct PaperFigure {
  planning::Heuristic heuristic;
  double ms;
};
constexpr PaperFigure kPaper[] = {{planning::Heuristic::kNone, 264.2},
                                  {planning::Heuristic::kEuclidean, 20.6},
                                  {planning::Heuristic::kWavefront, 14.6}};

struct Tally {
  int segments = 0;
  std::map<planning::PlanOutcome, int> outcomes;
  double total_ms = 0.0;
  double search_ms = 0.0;
  double wavefront_ms = 0.0;
  int64_t expansions = 0;
  int64_t heading_expansions = 0;  // The heading bound's backward search.
  double path_m = 0.0;             // Over successful segments.
  double cost_s = 0.0;             // Over successful segments.
  std::vector<double> ms;          // Per segment, for the common-subset speed-ups.
  // CPU ms of this thread per segment (CLOCK_THREAD_CPUTIME_ID): the fair
  // figure on a loaded machine, where wall time includes waiting for a core.
  std::vector<double> cpu_ms;

  int count(planning::PlanOutcome o) const {
    auto it = outcomes.find(o);
    return it == outcomes.end() ? 0 : it->second;
  }
  double Mean(double sum) const { return segments > 0 ? sum / segments : 0.0; }
  double MeanOverFirst(int n) const {
    double s = 0.0;
    n = std::min<int>(n, static_cast<int>(ms.size()));
    for (int i = 0; i < n; ++i) s += ms[i];
    return n > 0 ? s / n : 0.0;
  }
  double MeanCpu() const {
    double s = 0.0;
    for (const double v : cpu_ms) s += v;
    return cpu_ms.empty() ? 0.0 : s / static_cast<double>(cpu_ms.size());
  }
  // Nearest-rank 95th percentile of the per-segment CPU ms.
  double P95Cpu() const {
    if (cpu_ms.empty()) return 0.0;
    std::vector<double> sorted = cpu_ms;
    std::sort(sorted.begin(), sorted.end());
    const size_t rank = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(sorted.size())));
    return sorted[std::max<size_t>(rank, 1) - 1];
  }
};

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

struct Point {
  Eigen::Vector2d position;
  double heading;
};

// `count` points uniformly over the lattice cells reachable from `seed`, each
// clear of the inflated obstacles, with random headings.
std::vector<Point> RandomFreePoints(const planning::LatticePlanner& planner, const CellIndex& seed,
                                    int count, uint64_t rng_seed) {
  const CellIndex sources[] = {seed};
  const Wavefront reach = Wavefront::Propagate(planner.passable(), sources);
  std::vector<CellIndex> cells;
  const MapLimits& l = planner.passable().limits();
  for (int j = 0; j < l.height(); ++j) {
    for (int i = 0; i < l.width(); ++i) {
      if (reach.Distance(CellIndex(i, j)) != Wavefront::kUnreached) cells.emplace_back(i, j);
    }
  }
  std::vector<Point> points;
  if (cells.empty()) return points;
  std::mt19937_64 rng(rng_seed);
  std::uniform_int_distribution<size_t> pick(0, cells.size() - 1);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  while (static_cast<int>(points.size()) < count) {
    const Eigen::Vector2d p =
        l.CellCenter(cells[pick(rng)]) + l.resolution() * Eigen::Vector2d(jitter(rng), jitter(rng));
    const double heading = angle(rng);
    if (planner.IsClear(p)) points.push_back({p, heading});
  }
  return points;
}

// --check: every segment of every heuristic found a path. Prints each
// shortfall on stderr; returns the exit code.
int CheckEverySegmentFoundAPath(const std::map<planning::Heuristic, Tally>& tallies) {
  using planning::PlanOutcome;
  int failed = 0;
  for (const auto& [heuristic, t] : tallies) {
    const int ok = t.count(PlanOutcome::kOk);
    if (ok == t.segments) continue;
    ++failed;
    std::string outcomes;
    for (const auto& [outcome, n] : t.outcomes) {
      if (outcome == PlanOutcome::kOk) continue;
      outcomes += (outcomes.empty() ? "" : ", ") + std::to_string(n) + " " +
                  std::string(planning::PlanOutcomeName(outcome));
    }
    std::fprintf(stderr, "bench-plan: FAILED: %s: %d of %d segments found a path (%s)\n",
                 std::string(planning::HeuristicName(heuristic)).c_str(), ok, t.segments,
                 outcomes.c_str());
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace

void AddBenchPlanCommand(CLI::App& app, CommandRunner& runner) {
  struct Flags {
    std::string map;
    int points = 500;
    uint64_t seed = 1;
    int none_points = 40;
    double none_budget_ms = 3000.0;
    double budget_ms = 2000.0;
    int rooms = 14;
    double length = 60.0;
    uint64_t building_seed = 1;
    planning::LatticePlannerOptions planner;
    std::vector<std::string> heuristics = {"none", "euclidean", "wavefront"};
    bool json = false;
    bool check = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "bench-plan", "4D A* planning benchmark (paper §VI): ms per segment by heuristic");
  cmd->add_option("--map", flags->map, "ROS map YAML (default: a generated office building)");
  cmd->add_option("--points", flags->points, "Random free points, planned through in order")
      ->check(CLI::Range(2, 1'000'000))
      ->capture_default_str();
  cmd->add_option("--seed", flags->seed, "Seed of the points")->capture_default_str();
  cmd->add_option("--none-points", flags->none_points,
                  "Points for the (slow) run without heuristic: its first segments")
      ->check(CLI::Range(2, 1'000'000))
      ->capture_default_str();
  cmd->add_option("--none-budget-ms", flags->none_budget_ms,
                  "Time budget per segment without heuristic (ms)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--budget-ms", flags->budget_ms, "Time budget per segment, other heuristics (ms)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--resolution", flags->planner.lattice.resolution, "Lattice resolution (m)")
      ->check(CLI::Range(0.02, 1.0))
      ->capture_default_str();
  cmd->add_option("--heuristic-weight", flags->planner.heuristic_weight,
                  "Weighted A*: h multiplier (1 = optimal on the lattice)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--free-space-table", flags->planner.free_space_table_radius,
                  "Hybrid-A* obstacle-free cost table radius (lattice cells), 0 = off")
      ->check(CLI::Range(0, 200))
      ->capture_default_str();
  cmd->add_flag("--heading-bound", flags->planner.heading_bound,
                "Wavefront rows: also bound h by the (cell, heading) relaxed cost-to-go");
  cmd->add_flag("--octile-correction", flags->planner.octile_correction,
                "Divide the wavefront distance by 1.0824: strictly admissible, so weight 1 is "
                "optimal on the lattice");
  cmd->add_option("--penalty-weight", flags->planner.penalty_weight,
                  "Obstacle penalty weight (m), 0 = travel time only")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--rooms", flags->rooms, "Generated building: rooms")
      ->check(CLI::Range(1, 200))
      ->capture_default_str();
  cmd->add_option("--length", flags->length, "Generated building: corridor length (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--building-seed", flags->building_seed, "Generated building: seed")
      ->capture_default_str();
  cmd->add_option("--heuristics", flags->heuristics,
                  "Heuristics to run (rows): none, euclidean, wavefront")
      ->check(CLI::IsMember({"none", "euclidean", "wavefront"}))
      ->capture_default_str();
  cmd->add_flag("--json", flags->json, "Print JSON");
  cmd->add_flag("--check", flags->check,
                "Exit 1 unless every segment of every heuristic found a path");
  cmd->callback([flags, &runner] {
    runner.Set([flags]() -> int {
      using planning::Heuristic;
      using planning::PlanOutcome;
      const Status valid = planning::ValidateLatticeOptions(flags->planner.lattice);
      if (!valid.ok()) return ReportError(valid);

      // The floor plan and a seed cell in its main free space.
      Grid2D<uint8_t> occupancy;
      std::optional<Eigen::Vector2d> inside;
      std::string map_name = flags->map;
      if (!flags->map.empty()) {
        Result<Grid2D<uint8_t>> loaded = LoadOccupancy(flags->map);
        if (!loaded.ok()) return ReportError(loaded.status());
        occupancy = std::move(loaded).value();
      } else {
        sim::BuildingOptions building;
        building.rooms = flags->rooms;
        building.length = flags->length;
        building.seed = flags->building_seed;
        const int per_side = (building.rooms + 1) / 2;
        if (building.length < per_side * building.min_room_width) {
          return ReportError(InvalidArgumentError("--length " + std::to_string(building.length) +
                                                  " m cannot hold " + std::to_string(per_side) +
                                                  " rooms per side"));
        }
        sim::Building b = sim::GenerateBuilding(building);
        occupancy = std::move(b.occupancy);
        inside = b.start;
        map_name = "generated " + std::to_string(building.rooms) + "-room building (seed " +
                   std::to_string(building.seed) + ")";
      }
      const DistanceMap distances = DistanceMap::ComputeExact(
          planning::PlanningObstacles(occupancy),
          std::max(flags->planner.penalty_distance, flags->planner.inflation_radius) + 0.1);
      if (!inside) {  // The point of largest clearance.
        const std::vector<float>& d = distances.distances().data();
        const auto best = std::max_element(d.begin(), d.end()) - d.begin();
        inside = distances.limits().CellCenter(distances.limits().IndexToCell(best));
      }

      planning::LatticePlannerOptions options = flags->planner;
      options.time_budget = FromSeconds(flags->budget_ms / 1e3);
      planning::LatticePlanner planner(distances, options);
      planning::LatticePlannerOptions none_options = options;
      none_options.time_budget = FromSeconds(flags->none_budget_ms / 1e3);
      planning::LatticePlanner none_planner(distances, none_options);

      const CellIndex seed_cell = planner.passable().limits().WorldToCell(*inside);
      if (!planner.passable().ValueOr(seed_cell, 0)) {
        return ReportError(
            FailedPreconditionError(map_name + ": no free space where the robot fits"));
      }
      const std::vector<Point> points =
          RandomFreePoints(planner, seed_cell, flags->points, flags->seed);
      const int segments = static_cast<int>(points.size()) - 1;
      const int none_segments = std::min(segments, flags->none_points - 1);

      const auto selected = [&](Heuristic h) {
        return std::find(flags->heuristics.begin(), flags->heuristics.end(),
                         planning::HeuristicName(h)) != flags->heuristics.end();
      };
      std::map<Heuristic, Tally> tallies;
      for (const Heuristic h : {Heuristic::kWavefront, Heuristic::kEuclidean, Heuristic::kNone}) {
        if (!selected(h)) continue;
        Tally& tally = tallies[h];
        planning::LatticePlanner& p = h == Heuristic::kNone ? none_planner : planner;
        const int n = h == Heuristic::kNone ? none_segments : segments;
        for (int k = 0; k < n; ++k) {
          planning::PlanRequest request;
          request.start = Pose2(points[k].position, points[k].heading);
          request.goal = points[k + 1].position;
          const double cpu0 = ThreadCpuMs();
          const planning::PlanResult r = p.Plan(request, h);
          tally.cpu_ms.push_back(ThreadCpuMs() - cpu0);
          ++tally.segments;
          ++tally.outcomes[r.outcome];
          tally.total_ms += r.stats.total_ms;
          tally.search_ms += r.stats.search_ms;
          tally.wavefront_ms += r.stats.wavefront_ms;
          tally.expansions += r.stats.expansions;
          tally.heading_expansions += r.stats.heading_expansions;
          tally.ms.push_back(r.stats.total_ms);
          if (r.ok()) {
            tally.path_m += planning::PathLength(r.trajectory);
            tally.cost_s += r.cost;
          }
        }
      }

      const Tally& wave = tallies[Heuristic::kWavefront];
      const Tally& none = tallies[Heuristic::kNone];
      const Tally& euclid = tallies[Heuristic::kEuclidean];
      const double wave_common = wave.MeanOverFirst(none_segments);
      const double speedup_none =
          wave_common > 0 ? none.MeanOverFirst(none_segments) / wave_common : 0;
      const double speedup_euclid = wave.Mean(wave.total_ms) > 0
                                        ? euclid.Mean(euclid.total_ms) / wave.Mean(wave.total_ms)
                                        : 0;
      const MapLimits& fine = occupancy.limits();
      const MapLimits& lattice = planner.passable().limits();
      const auto paper_ms = [](Heuristic h) {
        for (const PaperFigure& f : kPaper) {
          if (f.heuristic == h) return f.ms;
        }
        return 0.0;
      };

      if (flags->json) {
        nlohmann::json rows = nlohmann::json::array();
        for (const Heuristic h : {Heuristic::kNone, Heuristic::kEuclidean, Heuristic::kWavefront}) {
          if (!selected(h)) continue;
          const Tally& t = tallies[h];
          const int ok = t.count(PlanOutcome::kOk);
          rows.push_back({
              {"heuristic", planning::HeuristicName(h)},
              {"segments", t.segments},
              {"ok", ok},
              {"budget_exceeded", t.count(PlanOutcome::kBudgetExceeded)},
              {"no_path", t.count(PlanOutcome::kNoPath)},
              {"start_or_goal_occupied",
               t.count(PlanOutcome::kStartOccupied) + t.count(PlanOutcome::kGoalOccupied)},
              {"mean_ms", t.Mean(t.total_ms)},
              {"mean_search_ms", t.Mean(t.search_ms)},
              {"mean_wavefront_ms", t.Mean(t.wavefront_ms)},
              {"mean_cpu_ms", t.MeanCpu()},
              {"p95_cpu_ms", t.P95Cpu()},
              {"mean_expansions", t.Mean(static_cast<double>(t.expansions))},
              {"mean_heading_expansions", t.Mean(static_cast<double>(t.heading_expansions))},
              {"mean_path_m", ok > 0 ? t.path_m / ok : 0.0},
              {"mean_cost_s", ok > 0 ? t.cost_s / ok : 0.0},
              {"paper_ms", paper_ms(h)},
          });
        }
        const nlohmann::json j = {
            {"map", map_name},
            {"map_cells", {fine.width(), fine.height()}},
            {"map_resolution", fine.resolution()},
            {"lattice_cells", {lattice.width(), lattice.height()}},
            {"lattice_resolution", lattice.resolution()},
            {"headings", planning::kNumHeadings},
            {"speeds", options.lattice.speeds},
            {"points", points.size()},
            {"seed", flags->seed},
            {"none_segments", none_segments},
            {"budget_ms", flags->budget_ms},
            {"none_budget_ms", flags->none_budget_ms},
            {"heuristic_weight", options.heuristic_weight},
            {"penalty_weight", options.penalty_weight},
            {"octile_correction", options.octile_correction},
            {"heading_bound", options.heading_bound},
            {"free_space_table_radius", options.free_space_table_radius},
            {"heuristics", rows},
            {"speedup_wavefront_over_none", speedup_none},
            {"speedup_wavefront_over_euclidean", speedup_euclid},
            {"paper_speedup_wavefront_over_none", 264.2 / 14.6},
        };
        std::printf("%s\n", j.dump(2).c_str());
        return flags->check ? CheckEverySegmentFoundAPath(tallies) : 0;
      }
      std::printf("map        %s: %d x %d cells at %.3f m (%.2f Mpx)\n", map_name.c_str(),
                  fine.width(), fine.height(), fine.resolution(), fine.num_cells() / 1e6);
      std::printf("lattice    %d x %d cells at %.2f m, %d headings, %zu speeds (top %.2f m/s)\n",
                  lattice.width(), lattice.height(), lattice.resolution(), planning::kNumHeadings,
                  options.lattice.speeds.size(), options.lattice.speeds.back());
      std::printf("search     heuristic weight %.2f, penalty weight %.2f m within %.2f m\n",
                  options.heuristic_weight, options.penalty_weight, options.penalty_distance);
      std::printf(
          "points     %zu (seed %llu): %d segments; none: first %d segments, budget %.0f ms\n",
          points.size(), static_cast<unsigned long long>(flags->seed), segments, none_segments,
          flags->none_budget_ms);
      std::printf("\n%-10s %8s %6s %7s %7s %9s %9s %9s %9s %9s %11s %8s %8s %9s\n", "heuristic",
                  "segments", "ok", "budget", "no_path", "mean_ms", "A*_ms", "wave_ms", "cpu_ms",
                  "cpu_p95", "expansions", "path_m", "cost_s", "paper_ms");
      for (const Heuristic h : {Heuristic::kNone, Heuristic::kEuclidean, Heuristic::kWavefront}) {
        if (!selected(h)) continue;
        const Tally& t = tallies[h];
        const int ok = t.count(PlanOutcome::kOk);
        std::printf(
            "%-10s %8d %6d %7d %7d %9.2f %9.2f %9.2f %9.2f %9.2f %11.0f %8.2f %8.2f %9.1f\n",
            std::string(planning::HeuristicName(h)).c_str(), t.segments, ok,
            t.count(PlanOutcome::kBudgetExceeded), t.count(PlanOutcome::kNoPath),
            t.Mean(t.total_ms), t.Mean(t.search_ms), t.Mean(t.wavefront_ms), t.MeanCpu(),
            t.P95Cpu(), t.Mean(static_cast<double>(t.expansions)), ok > 0 ? t.path_m / ok : 0.0,
            ok > 0 ? t.cost_s / ok : 0.0, paper_ms(h));
      }
      std::printf("\nspeed-up of wavefront over none (same %d segments): %.1fx (paper %.1fx)%s\n",
                  none_segments, speedup_none, 264.2 / 14.6,
                  none.count(PlanOutcome::kBudgetExceeded) > 0
                      ? "; a lower bound: 'none' hit its budget"
                      : "");
      std::printf("speed-up of wavefront over euclidean: %.1fx (paper %.1fx)\n", speedup_euclid,
                  20.6 / 14.6);
      return flags->check ? CheckEverySegmentFoundAPath(tallies) : 0;
    });
  });
}

}  // namespace cartomatic::apps
