// `cartomatic bench-explore [--map MAP.yaml] --robots 1,2,4,8,16 --runs 60
// --strategies minpos,nearest,greedy,hungarian [--seed S] [--out DIR] [--json]`: the
// paper's exploration benchmark (§V, Fig. 6) in the in-process simulation
// (robot/exploration/exploration_sim.h): per run the simulated time to 90 %
// and 99 % of the reachable area, total distance and overlap; per robot count
// and strategy their mean and standard deviation. With --out: every run and
// the summary as CSV, Fig. 6 as a PNG (mean time against robot count) and the
// mean coverage over time for each robot count. With --check the command fails
// (exit 1) unless every run reached 99 % of the reachable area within
// --max-time (simulated, so the check does not depend on the machine).
//
// Default map: $CARTOMATIC_DATA/maps/hospital_section.yaml (the paper's
// "hospital section"); with --generated-rooms, or when that file is missing,
// a generated office building.
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "robot/apps/commands.h"
#include "robot/apps/map_loading.h"
#include "robot/exploration/exploration_sim.h"
#include "robot/sim/building_generator.h"
#include "shared/io/file_util.h"
#include "shared/io/line_plot.h"

#ifndef CARTOMATIC_DATA_DEFAULT
#define CARTOMATIC_DATA_DEFAULT "../shared/data"
#endif

namespace cartomatic::apps {
namespace {

using exploration::ExplorationSimResult;

struct Job {
  std::string strategy;
  int robots = 0;
  int run = 0;
  uint64_t seed = 0;
};

struct RunRecord {
  Job job;
  ExplorationSimResult result;
  double wall_s = 0.0;
  double cpu_s = 0.0;  // CPU time of the thread that ran it.
};

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Stats {
  int n = 0;
  double mean = NAN;
  double std = NAN;
};

Stats Summarise(const std::vector<double>& v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  return s;
}

struct Cell {  // One (strategy, robot count).
  int runs = 0;
  int reached_99 = 0;
  Stats t90, t99, steps99, distance, overlap, work_cv, efficiency;
};

std::string Num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Spread of the work between robots: the coefficient of variation
// (population std / mean) of the robots' shares of the mapped area (each
// robot's first observations, ExplorationSimResult::robot_discovered); 0 for
// one robot or an even split. Path lengths would not do: every robot moves at
// constant speed until the end, so they are nearly equal.
double WorkSpread(const std::vector<double>& distances) {
  if (distances.size() < 2) return 0.0;
  double sum = 0.0;
  for (double d : distances) sum += d;
  const double mean = sum / static_cast<double>(distances.size());
  if (mean <= 0.0) return 0.0;
  double ss = 0.0;
  for (double d : distances) ss += (d - mean) * (d - mean);
  return std::sqrt(ss / static_cast<double>(distances.size())) / mean;
}

// The start seed of a run: the same for every strategy (paired comparison).
uint64_t RunSeed(uint64_t seed, int robots, int run) {
  return seed * 1'000'003ULL + static_cast<uint64_t>(robots) * 10'007ULL +
         static_cast<uint64_t>(run);
}

// --check: every run reached 99 % of the reachable area. Prints each run that
// did not on stderr; returns the exit code.
int CheckEveryRunReached99(const std::vector<std::optional<RunRecord>>& records) {
  int failed = 0;
  for (const std::optional<RunRecord>& rec : records) {
    const ExplorationSimResult& r = rec->result;
    if (r.time_to_99) continue;
    ++failed;
    std::fprintf(stderr,
                 "bench-explore: FAILED: %s, %d robots, run %d (seed %llu): coverage %.4f at the "
                 "end (%s after %.1f simulated s), below 0.99\n",
                 rec->job.strategy.c_str(), rec->job.robots, rec->job.run,
                 static_cast<unsigned long long>(rec->job.seed), r.final_coverage,
                 std::string(exploration::SimEndName(r.end)).c_str(), r.end_time);
  }
  if (failed > 0) {
    std::fprintf(stderr, "bench-explore: FAILED: %d of %zu runs did not reach 99 %%\n", failed,
                 records.size());
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace

void AddBenchExploreCommand(CLI::App& app, CommandRunner& runner) {
  struct Flags {
    std::string map;
    int generated_rooms = 0;
    double building_length = 0.0;  // 0: 4.5 m per room and side, at least 16 m.
    double room_depth = 0.0;       // 0: the generator's 4.5-6 m.
    std::string robots = "1,2,4,8,16";
    int runs = 60;
    std::string strategies = "minpos,nearest,greedy,hungarian";
    uint64_t seed = 1;
    std::string out;
    bool json = false;
    bool check = false;
    int threads = 0;
    std::vector<double> start;
    exploration::ExplorationSimOptions sim;
    exploration::ExplorationSceneOptions scene;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "bench-explore", "Multi-robot exploration benchmark (paper §V, Fig. 6) in simulation");
  cmd->add_option("--map", flags->map,
                  "ROS map YAML (default: $CARTOMATIC_DATA/maps/hospital_section.yaml)");
  cmd->add_option("--generated-rooms", flags->generated_rooms,
                  "Use a generated office building with this many rooms instead of a map")
      ->check(CLI::Range(0, 200));
  cmd->add_option("--building-length", flags->building_length,
                  "Corridor length of the generated building (m; default 4.5 m per room and side)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--room-depth", flags->room_depth,
                  "Depth of the generated building's rooms (m; default 4.5-6 m)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--robots", flags->robots, "Robot counts, comma-separated")
      ->capture_default_str();
  cmd->add_option("--runs", flags->runs, "Runs per robot count and strategy")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--strategies", flags->strategies, "Allocation strategies, comma-separated")
      ->capture_default_str();
  cmd->add_option("--seed", flags->seed, "Seed of the start positions")->capture_default_str();
  cmd->add_option("--out", flags->out, "Folder for runs.csv, summary.csv and the PNG plots");
  cmd->add_flag("--json", flags->json, "Print JSON instead of the table");
  cmd->add_flag("--check", flags->check,
                "Exit 1 unless every run reached 99 % of the reachable area within --max-time");
  cmd->add_option("--threads", flags->threads, "Parallel runs (default: all cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_option("--start", flags->start, "Start area centre X,Y (m; default: most open point)")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--start-radius", flags->sim.start_radius, "Start area radius (m)")
      ->capture_default_str();
  cmd->add_option("--speed", flags->sim.speed, "Robot speed (m/s)")->capture_default_str();
  cmd->add_option("--time-step", flags->sim.time_step, "Simulated seconds per step")
      ->capture_default_str();
  cmd->add_option("--max-time", flags->sim.max_time, "Simulated time limit per run (s)")
      ->capture_default_str();
  cmd->add_option("--sensor-range", flags->sim.sensor_range, "LIDAR range (m)")
      ->capture_default_str();
  cmd->add_option("--map-subsample", flags->scene.map_subsample,
                  "Shared map cell = this many floor-plan cells")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  cmd->callback([flags, &runner] {
    runner.Set([flags]() -> int {
      // A run allocates and frees a few megabytes of wavefronts per planning
      // round; glibc's default thresholds hand them back to the kernel and
      // fault them in again (13 % of a 16-robot run). Keep them in the heap.
      mallopt(M_MMAP_THRESHOLD, 64 << 20);
      mallopt(M_TRIM_THRESHOLD, 512 << 20);
      // Robot counts and strategies.
      std::vector<int> counts;
      for (const std::string& s : Split(flags->robots)) {
        char* end = nullptr;
        const long v = std::strtol(s.c_str(), &end, 10);
        if (*end != '\0' || v < 1 || v > 64) {
          return ReportError(InvalidArgumentError("--robots: '" + s + "' is not a count in 1..64"));
        }
        counts.push_back(static_cast<int>(v));
      }
      const std::vector<std::string> strategies = Split(flags->strategies);
      if (counts.empty() || strategies.empty()) {
        return ReportError(InvalidArgumentError("--robots and --strategies must not be empty"));
      }
      for (const std::string& s : strategies) {
        exploration::ExplorationSimOptions o = flags->sim;
        o.strategy = s;
        const Status valid = exploration::ValidateExplorationSimOptions(o);
        if (!valid.ok()) return ReportError(valid);
      }

      // The floor plan.
      Grid2D<uint8_t> occupancy;
      std::string map_name;
      std::string map_path = flags->map;
      if (map_path.empty() && flags->generated_rooms == 0) {
        const char* env = std::getenv("CARTOMATIC_DATA");
        map_path = std::string(env ? env : CARTOMATIC_DATA_DEFAULT) + "/maps/hospital_section.yaml";
        if (!std::filesystem::exists(map_path)) {
          std::fprintf(stderr,
                       "note: %s not found (set CARTOMATIC_DATA); using a generated 14-room "
                       "building instead\n",
                       map_path.c_str());
          map_path.clear();
          flags->generated_rooms = 14;
        }
      }
      exploration::ExplorationSceneOptions scene_options = flags->scene;
      if (flags->start.size() == 2)
        scene_options.start = Eigen::Vector2d(flags->start[0], flags->start[1]);
      if (flags->generated_rooms > 0) {
        sim::BuildingOptions b;
        b.rooms = flags->generated_rooms;
        const int per_side = (b.rooms + 1) / 2;
        b.length =
            flags->building_length > 0 ? flags->building_length : std::max(16.0, per_side * 4.5);
        if (flags->room_depth > 0) b.min_room_depth = b.max_room_depth = flags->room_depth;
        if (b.length < per_side * b.min_room_width) {
          return ReportError(InvalidArgumentError(
              "--building-length " + std::to_string(b.length) + " m is too short for " +
              std::to_string(per_side) + " rooms per side of at least " +
              std::to_string(b.min_room_width) + " m"));
        }
        sim::Building building = sim::GenerateBuilding(b);
        occupancy = std::move(building.occupancy);
        if (!scene_options.start) scene_options.start = building.start;
        map_name = "generated " + std::to_string(b.rooms) + "-room building";
      } else {
        Result<Grid2D<uint8_t>> loaded = LoadOccupancy(map_path);
        if (!loaded.ok()) return ReportError(loaded.status());
        occupancy = std::move(loaded).value();
        map_name = map_path;
      }
      Result<exploration::ExplorationScene> scene =
          exploration::ExplorationScene::Create(std::move(occupancy), scene_options);
      if (!scene.ok()) return ReportError(scene.status());
      const MapLimits& fine = scene->world().limits();

      // All runs, in parallel; each is a pure function of (scene, options).
      std::vector<Job> jobs;
      // Run-major order (run 0 of every point first), so an interrupted job's
      // runs_partial.csv covers every (strategy, robot count) alike; the
      // biggest teams first within a run to keep the threads busy at the end.
      for (int run = 0; run < flags->runs; ++run) {
        for (auto it = counts.rbegin(); it != counts.rend(); ++it) {
          for (const std::string& s : strategies) {
            jobs.push_back({s, *it, run, RunSeed(flags->seed, *it, run)});
          }
        }
      }
      std::vector<std::optional<RunRecord>> records(jobs.size());
      const double cell_area = fine.resolution() * fine.resolution();
      const double reachable_m2 = static_cast<double>(scene->reachable_cells()) * cell_area;
      // Every finished run is appended here at once (an interrupted job keeps them).
      std::FILE* partial = nullptr;
      std::mutex partial_mutex;
      if (!flags->out.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(flags->out, ec);
        partial = std::fopen((flags->out + "/runs_partial.csv").c_str(), "w");
        if (partial == nullptr) {
          return ReportError(UnavailableError("cannot write " + flags->out + "/runs_partial.csv"));
        }
        std::fprintf(partial,
                     "strategy,robots,run,seed,time_to_90_s,time_to_99_s,total_distance_m,overlap,"
                     "work_cv,final_coverage,cpu_s\n");
        std::fflush(partial);
      }
      std::atomic<size_t> next{0}, done{0};
      std::mutex error_mutex;
      std::optional<Status> error;
      const int threads = flags->threads > 0
                              ? flags->threads
                              : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
      const auto started = std::chrono::steady_clock::now();
      auto worker = [&] {
        for (size_t k = next++; k < jobs.size(); k = next++) {
          exploration::ExplorationSimOptions o = flags->sim;
          o.strategy = jobs[k].strategy;
          o.robots = jobs[k].robots;
          o.seed = jobs[k].seed;
          const auto t0 = std::chrono::steady_clock::now();
          const double cpu0 = ThreadCpuSeconds();
          Result<ExplorationSimResult> r = exploration::RunExplorationSim(*scene, o);
          const double cpu = ThreadCpuSeconds() - cpu0;
          const double wall =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          if (!r.ok()) {
            std::lock_guard<std::mutex> lock(error_mutex);
            error =
                r.status().WithContext(jobs[k].strategy + ", " + std::to_string(jobs[k].robots) +
                                       " robots, run " + std::to_string(jobs[k].run));
            next = jobs.size();
            return;
          }
          r->map = Grid2D<uint8_t>();  // Not kept: 900 maps would not fit.
          if (partial != nullptr) {
            std::lock_guard<std::mutex> lock(partial_mutex);
            std::fprintf(partial, "%s,%d,%d,%llu,%s,%s,%.2f,%.4f,%.4f,%.4f,%.3f\n",
                         jobs[k].strategy.c_str(), jobs[k].robots, jobs[k].run,
                         static_cast<unsigned long long>(jobs[k].seed),
                         Num(r->time_to_90.value_or(NAN), 1).c_str(),
                         Num(r->time_to_99.value_or(NAN), 1).c_str(), r->total_distance, r->overlap,
                         WorkSpread(r->robot_discovered), r->final_coverage, cpu);
            std::fflush(partial);
          }
          records[k] = RunRecord{jobs[k], std::move(r).value(), wall, cpu};
          const size_t d = ++done;
          if (!flags->json && (d % 25 == 0 || d == jobs.size())) {
            std::fprintf(
                stderr, "\r%zu / %zu runs, %.0f s", d, jobs.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
          }
        }
      };
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
      for (std::thread& t : pool) t.join();
      if (!flags->json) std::fprintf(stderr, "\n");
      if (partial != nullptr) std::fclose(partial);
      double cpu_total = 0.0;
      for (const auto& rec : records) {
        if (rec) cpu_total += rec->cpu_s;
      }
      if (error) return ReportError(*error);
      const double wall_total =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

      // Summary per (strategy, robots).
      std::map<std::pair<std::string, int>, Cell> cells;
      for (const std::string& s : strategies) {
        for (int robots : counts) {
          std::vector<double> t90, t99, steps99, distance, overlap, work_cv, efficiency;
          Cell cell;
          for (const auto& rec : records) {
            if (rec->job.strategy != s || rec->job.robots != robots) continue;
            const ExplorationSimResult& r = rec->result;
            ++cell.runs;
            if (r.time_to_90) t90.push_back(*r.time_to_90);
            if (r.time_to_99) {
              ++cell.reached_99;
              t99.push_back(*r.time_to_99);
              steps99.push_back(r.steps_to_99);
            }
            distance.push_back(r.total_distance);
            overlap.push_back(r.overlap);
            work_cv.push_back(WorkSpread(r.robot_discovered));
            // Explore-Bench's efficiency: area known per metre travelled.
            if (r.total_distance > 0)
              efficiency.push_back(r.final_coverage * reachable_m2 / r.total_distance);
          }
          cell.t90 = Summarise(t90);
          cell.t99 = Summarise(t99);
          cell.steps99 = Summarise(steps99);
          cell.distance = Summarise(distance);
          cell.overlap = Summarise(overlap);
          cell.work_cv = Summarise(work_cv);
          cell.efficiency = Summarise(efficiency);
          cells[{s, robots}] = cell;
        }
      }
      // Improvement over nearest frontier in mean time to 99 %, per count and on average.
      auto gain = [&](const std::string& s, int robots) -> double {
        const auto it = cells.find({"nearest", robots});
        if (it == cells.end() || s == "nearest") return NAN;
        return 1.0 - cells[{s, robots}].t99.mean / it->second.t99.mean;
      };
      std::map<std::string, double> mean_gain;
      for (const std::string& s : strategies) {
        double sum = 0.0;
        int n = 0;
        for (int robots : counts) {
          const double g = gain(s, robots);
          if (std::isfinite(g)) {
            sum += g;
            ++n;
          }
        }
        mean_gain[s] = n > 0 ? sum / n : NAN;
      }

      // Files.
      if (!flags->out.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(flags->out, ec);
        if (ec) {
          return ReportError(UnavailableError("cannot create " + flags->out + ": " + ec.message()));
        }
        std::string runs_csv =
            "strategy,robots,run,seed,time_to_90_s,time_to_99_s,steps_to_90,steps_to_99,"
            "total_distance_m,overlap,work_cv,final_coverage,end,end_time_s,decisions,blacklisted,"
            "wall_s,cpu_s\n";
        for (const auto& rec : records) {
          const ExplorationSimResult& r = rec->result;
          runs_csv += rec->job.strategy + "," + std::to_string(rec->job.robots) + "," +
                      std::to_string(rec->job.run) + "," + std::to_string(rec->job.seed) + "," +
                      Num(r.time_to_90.value_or(NAN), 1) + "," +
                      Num(r.time_to_99.value_or(NAN), 1) + "," + std::to_string(r.steps_to_90) +
                      "," + std::to_string(r.steps_to_99) + "," + Num(r.total_distance, 2) + "," +
                      Num(r.overlap, 4) + "," + Num(WorkSpread(r.robot_discovered), 4) + "," +
                      Num(r.final_coverage, 4) + "," + std::string(exploration::SimEndName(r.end)) +
                      "," + Num(r.end_time, 1) + "," + std::to_string(r.decisions) + "," +
                      std::to_string(r.blacklisted) + "," + Num(rec->wall_s, 3) + "," +
                      Num(rec->cpu_s, 3) + "\n";
        }
        std::string summary_csv =
            "strategy,robots,runs,reached_99,mean_time_to_90_s,std_time_to_90_s,"
            "mean_time_to_99_s,std_time_to_99_s,mean_steps_to_99,mean_distance_m,std_distance_m,"
            "mean_overlap,mean_work_cv,mean_efficiency_m2_per_m,gain_vs_nearest\n";
        for (const std::string& s : strategies) {
          for (int robots : counts) {
            const Cell& c = cells[{s, robots}];
            summary_csv += s + "," + std::to_string(robots) + "," + std::to_string(c.runs) + "," +
                           std::to_string(c.reached_99) + "," + Num(c.t90.mean, 1) + "," +
                           Num(c.t90.std, 1) + "," + Num(c.t99.mean, 1) + "," + Num(c.t99.std, 1) +
                           "," + Num(c.steps99.mean, 1) + "," + Num(c.distance.mean, 1) + "," +
                           Num(c.distance.std, 1) + "," + Num(c.overlap.mean, 3) + "," +
                           Num(c.work_cv.mean, 3) + "," + Num(c.efficiency.mean, 3) + "," +
                           Num(gain(s, robots), 4) + "\n";
          }
        }
        for (const auto& [name, text] :
             {std::pair{"runs.csv", runs_csv}, std::pair{"summary.csv", summary_csv}}) {
          const Status st = io::WriteFileAtomically(flags->out + "/" + name, text);
          if (!st.ok()) return ReportError(st);
        }

        // Fig. 6: mean time to 99 % (solid, +-1 std) and 90 % (dashed) against robots.
        std::vector<io::PlotSeries> fig6;
        std::vector<double> xs(counts.begin(), counts.end());
        for (size_t k = 0; k < strategies.size(); ++k) {
          io::PlotSeries t99, t90;
          t99.label = strategies[k] + " 99 %";
          t90.label = strategies[k] + " 90 %";
          for (int robots : counts) {
            const Cell& c = cells[{strategies[k], robots}];
            t99.x.push_back(robots);
            t99.y.push_back(c.t99.mean);
            t99.error.push_back(c.t99.std);
            t90.x.push_back(robots);
            t90.y.push_back(c.t90.mean);
          }
          t90.dashed = true;
          t90.markers = false;
          fig6.push_back(t99);
          fig6.push_back(t90);
        }
        // Same colour for a strategy's two lines.
        constexpr std::array<std::array<uint8_t, 3>, 4> kColours = {
            {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {148, 103, 189}}};
        for (size_t k = 0; k < fig6.size(); ++k)
          fig6[k].color = kColours[(k / 2) % kColours.size()];
        io::LinePlotOptions plot;
        plot.title = "Exploration time, " + std::to_string(flags->runs) + " runs per point";
        plot.x_label = "robots";
        plot.y_label = "simulated time (s), mean +- std";
        plot.log2_x = true;
        plot.x_ticks = xs;
        Status st = io::WriteLinePlotPng(flags->out + "/fig6_time.png", fig6, plot);
        if (!st.ok()) return ReportError(st);

        // Mean coverage over time, one plot per robot count (a run that has
        // stopped keeps its last value).
        for (int robots : counts) {
          double horizon = 0.0;
          for (const auto& rec : records) {
            if (rec->job.robots == robots) horizon = std::max(horizon, rec->result.end_time);
          }
          std::vector<io::PlotSeries> curves;
          for (size_t k = 0; k < strategies.size(); ++k) {
            const std::string& s = strategies[k];
            io::PlotSeries curve;
            curve.label = s;
            curve.color = kColours[k % kColours.size()];
            curve.markers = false;
            const int samples = 200;
            for (int q = 0; q <= samples; ++q) {
              const double t = horizon * q / samples;
              double sum = 0.0;
              int n = 0;
              for (const auto& rec : records) {
                if (rec->job.robots != robots || rec->job.strategy != s) continue;
                const auto& cov = rec->result.coverage;
                auto it = std::upper_bound(cov.begin(), cov.end(), t,
                                           [](double v, const auto& c) { return v < c.time; });
                sum += it == cov.begin() ? 0.0 : std::prev(it)->coverage;
                ++n;
              }
              curve.x.push_back(t);
              curve.y.push_back(n > 0 ? 100.0 * sum / n : NAN);
            }
            curves.push_back(std::move(curve));
          }
          io::LinePlotOptions cp;
          cp.title =
              "Mean coverage, " + std::to_string(robots) + " robot" + (robots > 1 ? "s" : "");
          cp.x_label = "simulated time (s)";
          cp.y_label = "reachable area known (%)";
          cp.y_max = 100.0;
          st = io::WriteLinePlotPng(
              flags->out + "/coverage_" + std::to_string(robots) + "_robots.png", curves, cp);
          if (!st.ok()) return ReportError(st);
        }
      }

      if (flags->json) {
        nlohmann::json rows = nlohmann::json::array();
        for (const std::string& s : strategies) {
          for (int robots : counts) {
            const Cell& c = cells[{s, robots}];
            auto num = [](double v) {
              return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
            };
            rows.push_back({{"strategy", s},
                            {"robots", robots},
                            {"runs", c.runs},
                            {"reached_99", c.reached_99},
                            {"mean_time_to_90_s", num(c.t90.mean)},
                            {"std_time_to_90_s", num(c.t90.std)},
                            {"mean_time_to_99_s", num(c.t99.mean)},
                            {"std_time_to_99_s", num(c.t99.std)},
                            {"mean_steps_to_99", num(c.steps99.mean)},
                            {"mean_distance_m", num(c.distance.mean)},
                            {"mean_overlap", num(c.overlap.mean)},
                            {"mean_work_cv", num(c.work_cv.mean)},
                            {"mean_efficiency_m2_per_m", num(c.efficiency.mean)},
                            {"gain_vs_nearest", num(gain(s, robots))}});
          }
        }
        nlohmann::json gains = nlohmann::json::object();
        for (const auto& [s, g] : mean_gain) {
          if (std::isfinite(g)) gains[s] = g;
        }
        const nlohmann::json j = {
            {"map", map_name},
            {"map_cells", {fine.width(), fine.height()}},
            {"map_resolution", fine.resolution()},
            {"shared_map_resolution", scene->map_limits().resolution()},
            {"reachable_m2", scene->reachable_cells() * fine.resolution() * fine.resolution()},
            {"start", {scene->start().x(), scene->start().y()}},
            {"runs", flags->runs},
            {"seed", flags->seed},
            {"speed", flags->sim.speed},
            {"time_step", flags->sim.time_step},
            {"sensor_range", flags->sim.sensor_range},
            {"wall_s", wall_total},
            {"cpu_s", cpu_total},
            {"results", rows},
            {"mean_gain_vs_nearest", gains},
            {"paper_gain_vs_nearest", 0.13}};
        std::printf("%s\n", j.dump(2).c_str());
        return flags->check ? CheckEveryRunReached99(records) : 0;
      }
      std::printf("map        %s: %d x %d cells at %.3f m; shared map at %.3f m\n",
                  map_name.c_str(), fine.width(), fine.height(), fine.resolution(),
                  scene->map_limits().resolution());
      std::printf("reachable  %.1f m2 from the start area at (%.2f, %.2f), radius %.1f m\n",
                  scene->reachable_cells() * fine.resolution() * fine.resolution(),
                  scene->start().x(), scene->start().y(), flags->sim.start_radius);
      std::printf(
          "robots     %.2f m/s, step %.2f s, LIDAR %.0f deg / %.1f m; %d runs per point, "
          "seed %llu, %.0f s wall on %d threads, %.0f s CPU in the runs\n",
          flags->sim.speed, flags->sim.time_step, flags->sim.field_of_view * 180 / M_PI,
          flags->sim.sensor_range, flags->runs, static_cast<unsigned long long>(flags->seed),
          wall_total, threads, cpu_total);
      std::printf("\n%-9s %6s %7s %16s %16s %8s %10s %8s %7s %8s %9s\n", "strategy", "robots",
                  "99%_ok", "t99_s (std)", "t90_s (std)", "steps99", "dist_m", "overlap", "work_cv",
                  "m2_per_m", "vs_near");
      for (int robots : counts) {
        for (const std::string& s : strategies) {
          const Cell& c = cells[{s, robots}];
          const double g = gain(s, robots);
          std::printf(
              "%-9s %6d %3d/%-3d %8.1f (%5.1f) %8.1f (%5.1f) %8.0f %10.1f %8.3f %7.3f %8.3f %8s\n",
              s.c_str(), robots, c.reached_99, c.runs, c.t99.mean, c.t99.std, c.t90.mean, c.t90.std,
              c.steps99.mean, c.distance.mean, c.overlap.mean, c.work_cv.mean, c.efficiency.mean,
              std::isfinite(g) ? (Num(100 * g, 1) + "%").c_str() : "");
        }
      }
      std::printf("\nmean time to 99 %% vs nearest frontier, averaged over robot counts:");
      for (const auto& [s, g] : mean_gain) {
        if (std::isfinite(g)) std::printf("  %s %+.1f %%", s.c_str(), -100 * g);
      }
      std::printf("\n(paper, Fig. 6: MinPos and greedy about 13 %% fewer steps than nearest)\n");
      return flags->check ? CheckEveryRunReached99(records) : 0;
    });
  });
}

}  // namespace cartomatic::apps
