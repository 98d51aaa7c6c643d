// scale_bench (issue 17 §4): whole lockstep missions of `cartomatic mission`
// (simulator, one minirex-node per robot and the ground station, over DDS) at
// several robot counts, and what they cost: real-time factor, CPU, DDS
// bandwidth per robot, memory per node and the station's database size. It
// writes the figures as JSON and the plot of docs/benchmarks.md ("Scale") as
// an SVG: real-time factor, CPU and bandwidth against robot count.
//
//   scale_bench --world hospital_section --robots 1,2,5,10,20 --time-limit 120
//       --out /tmp/scale --svg docs/scale_robots.svg [--check]   (one line)
//
// Worlds: hospital_section (the reference floor plan, $CARTOMATIC_DATA; exit
// 77 without it), hospital_floor (sim::HospitalFloorOptions, 120 rooms,
// ~8,900 m²) and small (6 rooms along 18 m, tests/mission_test.cpp's). With
// --check it fails (exit 1) unless every mission ended without a failure, each
// robot's DDS bandwidth stayed <= 20 kB/s (the limit), coverage reached
// --min-coverage and the plot holds every run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "robot/sim/building_generator.h"
#include "shared/core/status.h"
#include "shared/io/file_util.h"
#include "shared/process/process_group.h"

namespace cartomatic::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kBandwidthLimit = 20000.0;  // Issue 17 §4: bytes/s per robot.

struct RunFigures {
  int robots = 0;
  std::string outcome;
  std::string failure;  // Empty when the mission reported none.
  double sim_s = 0, wall_s = 0, rtf = 0, coverage = 0;
  std::optional<double> t90, t99;
  double cpu_total_s = 0;           // Every process of the mission.
  double cpu_cores = 0;             // cpu_total_s / wall_s.
  double node_cpu_per_sim = 0;      // Mean CPU s of a node per simulated s.
  double sim_cpu_per_sim = 0;       // The simulator's CPU s per simulated s.
  double station_cpu_per_sim = 0;   // The ground station's CPU s per simulated s.
  double node_cpu_max_per_sim = 0;  // The busiest node's CPU s per simulated s.
  double bw_mean = 0, bw_max = 0;   // RobotState + MapTile bytes per simulated s per robot.
  double node_rss_max = 0, station_rss = 0, sim_rss = 0;  // MiB.
  double db_bytes = 0;                                    // The station's data folder.
  double load_before = 0, load_after = 0;
};

double Load1() {
  double load[1] = {0};
  return getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

double FolderBytes(const fs::path& dir) {
  double total = 0;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return 0;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (it->is_regular_file(ec)) total += static_cast<double>(it->file_size(ec));
  }
  return total;
}

std::string BinDir() { return fs::read_symlink("/proc/self/exe").parent_path().string(); }

// The scenario's world: {"map": ...} or {"building": {...}}; an error text when
// the reference data is missing.
std::optional<json> World(const std::string& name, std::string* error) {
  if (name == "hospital_section") {
    const char* data = std::getenv("CARTOMATIC_DATA");
    const std::string map =
        std::string(data && *data ? data : "../shared/data") + "/maps/hospital_section.yaml";
    if (!fs::exists(map)) {
      *error = "no reference floor plan at " + map + " (set CARTOMATIC_DATA)";
      return std::nullopt;
    }
    return json{{"map", fs::absolute(map).string()}};
  }
  if (name == "hospital_floor") {
    const sim::BuildingOptions b = sim::HospitalFloorOptions(3);
    return json{{"building",
                 {{"seed", b.seed},
                  {"wings", b.wings},
                  {"rooms", b.rooms},
                  {"length", b.length},
                  {"resolution", b.resolution},
                  {"wall_cells", b.wall_cells},
                  {"min_room_depth", b.min_room_depth},
                  {"max_room_depth", b.max_room_depth}}}};
  }
  if (name == "small") {
    return json{
        {"building",
         {{"rooms", 6}, {"length", 18.0}, {"resolution", 0.05}, {"seed", 3}, {"wall_cells", 3}}}};
  }
  *error = "--world: unknown world '" + name + "' (hospital_section, hospital_floor, small)";
  return std::nullopt;
}

double Num(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

// The figures of one mission from its summary.json and output folder.
RunFigures Figures(int robots, const json& s, const fs::path& out) {
  RunFigures f;
  f.robots = robots;
  f.outcome = s.value("outcome", "");
  if (s.contains("failure") && s["failure"].is_string()) f.failure = s["failure"];
  f.sim_s = Num(s, "mission_sim_seconds");
  f.wall_s = Num(s, "mission_wall_seconds");
  f.rtf = Num(s, "real_time_factor");
  f.coverage = Num(s, "coverage");
  if (s.contains("time_to_90_s") && s["time_to_90_s"].is_number()) f.t90 = s["time_to_90_s"];
  if (s.contains("time_to_99_s") && s["time_to_99_s"].is_number()) f.t99 = s["time_to_99_s"];
  const double wall = Num(s, "wall_seconds");
  double node_cpu = 0;
  int nodes = 0;
  for (const json& p : s.value("processes", json::array())) {
    const double cpu = Num(p, "cpu_seconds");
    const double rss = Num(p, "peak_rss_mib");
    const std::string name = p.value("name", "");
    f.cpu_total_s += cpu;
    if (name.rfind("robot_", 0) == 0) {
      node_cpu += cpu;
      ++nodes;
      f.node_rss_max = std::max(f.node_rss_max, rss);
      if (f.sim_s > 0) f.node_cpu_max_per_sim = std::max(f.node_cpu_max_per_sim, cpu / f.sim_s);
    } else if (name == "gcs") {
      f.station_rss = rss;
      if (f.sim_s > 0) f.station_cpu_per_sim = cpu / f.sim_s;
    } else if (name == "sim") {
      f.sim_rss = rss;
      if (f.sim_s > 0) f.sim_cpu_per_sim = cpu / f.sim_s;
    }
  }
  // CPU is sampled over the processes' whole lives (start-up and the
  // station's keyframe wait included): per simulated second is an upper bound.
  if (nodes > 0 && f.sim_s > 0) f.node_cpu_per_sim = node_cpu / nodes / f.sim_s;
  if (wall > 0) f.cpu_cores = f.cpu_total_s / wall;
  if (s.contains("dds_bytes_per_robot_per_s")) {
    f.bw_mean = Num(s["dds_bytes_per_robot_per_s"], "fleet_mean");
    f.bw_max = Num(s["dds_bytes_per_robot_per_s"], "fleet_max");
  }
  f.db_bytes = FolderBytes(out / "gcs");
  return f;
}

json ToJson(const RunFigures& f) {
  const auto opt = [](const std::optional<double>& x) { return x ? json(*x) : json(nullptr); };
  return {{"robots", f.robots},
          {"outcome", f.outcome},
          {"failure", f.failure.empty() ? json(nullptr) : json(f.failure)},
          {"simulated_s", f.sim_s},
          {"mission_wall_s", f.wall_s},
          {"real_time_factor", f.rtf},
          {"coverage", f.coverage},
          {"time_to_90_s", opt(f.t90)},
          {"time_to_99_s", opt(f.t99)},
          {"cpu_total_s", f.cpu_total_s},
          {"cpu_cores", f.cpu_cores},
          {"node_cpu_s_per_sim_s", f.node_cpu_per_sim},
          {"node_cpu_s_per_sim_s_max", f.node_cpu_max_per_sim},
          {"sim_cpu_s_per_sim_s", f.sim_cpu_per_sim},
          {"station_cpu_s_per_sim_s", f.station_cpu_per_sim},
          {"bandwidth_per_robot_mean_Bps", f.bw_mean},
          {"bandwidth_per_robot_max_Bps", f.bw_max},
          {"node_peak_rss_max_mib", f.node_rss_max},
          {"station_peak_rss_mib", f.station_rss},
          {"sim_peak_rss_mib", f.sim_rss},
          {"station_db_bytes", f.db_bytes},
          {"load_before", f.load_before},
          {"load_after", f.load_after}};
}

// The figures ToJson wrote (what the plot needs and the checks read).
RunFigures FromJson(const json& j) {
  RunFigures f;
  f.robots = j.value("robots", 0);
  f.outcome = j.value("outcome", "");
  if (j.contains("failure") && j["failure"].is_string()) f.failure = j["failure"];
  f.sim_s = Num(j, "simulated_s");
  f.wall_s = Num(j, "mission_wall_s");
  f.rtf = Num(j, "real_time_factor");
  f.coverage = Num(j, "coverage");
  f.cpu_total_s = Num(j, "cpu_total_s");
  f.cpu_cores = Num(j, "cpu_cores");
  f.node_cpu_per_sim = Num(j, "node_cpu_s_per_sim_s");
  f.bw_mean = Num(j, "bandwidth_per_robot_mean_Bps");
  f.bw_max = Num(j, "bandwidth_per_robot_max_Bps");
  return f;
}

// One panel of the plot: y against robot count on a log axis, with an
// optional dashed target line.
struct Series {
  std::string label, colour;
  std::vector<double> y;
};

std::string Fmt(double x, int digits = 3) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

void Panel(std::ostringstream& svg, double x0, const std::string& title,
           const std::vector<int>& robots, const std::vector<Series>& series,
           std::optional<double> target, const std::string& target_label) {
  const double w = 300, h = 220, left = 50, top = 40, pw = w - left - 15, ph = h - 70;
  double ymax = target.value_or(0.0);
  for (const Series& s : series) {
    for (double v : s.y) ymax = std::max(ymax, v);
  }
  ymax = ymax > 0 ? ymax * 1.15 : 1.0;
  const double lx0 = std::log(std::max(1, robots.front()));
  const double lx1 = std::log(std::max(robots.back(), robots.front() + 1));
  const auto X = [&](int n) { return x0 + left + pw * (std::log(n) - lx0) / (lx1 - lx0); };
  const auto Y = [&](double v) { return top + ph * (1.0 - v / ymax); };
  svg << "<text x='" << x0 + w / 2 << "' y='20' text-anchor='middle' font-size='13'>" << title
      << "</text>\n";
  svg << "<rect x='" << x0 + left << "' y='" << top << "' width='" << pw << "' height='" << ph
      << "' fill='none' stroke='#888'/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double v = ymax * k / 4;
    svg << "<text x='" << x0 + left - 4 << "' y='" << Y(v) + 4
        << "' text-anchor='end' font-size='10'>" << Fmt(v, 2) << "</text>\n";
  }
  for (int n : robots) {
    svg << "<text x='" << X(n) << "' y='" << top + ph + 14
        << "' text-anchor='middle' font-size='10'>" << n << "</text>\n";
  }
  svg << "<text x='" << x0 + left + pw / 2 << "' y='" << top + ph + 30
      << "' text-anchor='middle' font-size='11'>robots</text>\n";
  if (target) {
    svg << "<line x1='" << x0 + left << "' x2='" << x0 + left + pw << "' y1='" << Y(*target)
        << "' y2='" << Y(*target) << "' stroke='#c00' stroke-dasharray='4 3'/>\n";
    svg << "<text x='" << x0 + left + pw - 2 << "' y='" << Y(*target) - 3
        << "' text-anchor='end' font-size='9' fill='#c00'>" << target_label << "</text>\n";
  }
  double legend_y = top + ph + 44;
  for (const Series& s : series) {
    std::string points;
    for (size_t k = 0; k < s.y.size(); ++k) {
      points += Fmt(X(robots[k]), 6) + "," + Fmt(Y(s.y[k]), 6) + " ";
      svg << "<circle class='point' cx='" << X(robots[k]) << "' cy='" << Y(s.y[k])
          << "' r='3' fill='" << s.colour << "'/>\n";
    }
    svg << "<polyline points='" << points << "' fill='none' stroke='" << s.colour << "'/>\n";
    svg << "<text x='" << x0 + left << "' y='" << legend_y << "' font-size='10' fill='" << s.colour
        << "'>" << s.label << "</text>\n";
    legend_y += 12;
  }
}

// The three panels: real-time factor (measured, and the ceiling on two idle
// cores from the CPU per simulated second, which holds on a loaded machine),
// CPU, bandwidth per robot.
std::string PlotSvg(const std::vector<RunFigures>& runs, const std::string& caption) {
  std::vector<int> robots;
  Series rtf{"real-time factor (lockstep, measured)", "#1f6fd0", {}};
  Series ceiling{"ceiling on 2 idle cores (2 / all CPU s per sim s)", "#9f1f6f", {}};
  Series all{"CPU s per simulated s, all processes", "#d06f1f", {}};
  Series node{"CPU s per simulated s, per node", "#2f9f4f", {}};
  Series mean{"mean per robot (kB/s)", "#1f6fd0", {}};
  Series max{"max per robot (kB/s)", "#7f3fbf", {}};
  for (const RunFigures& f : runs) {
    robots.push_back(f.robots);
    rtf.y.push_back(f.rtf);
    const double per_sim = f.sim_s > 0 ? f.cpu_total_s / f.sim_s : 0.0;
    ceiling.y.push_back(per_sim > 0 ? 2.0 / per_sim : 0.0);
    all.y.push_back(per_sim);
    node.y.push_back(f.node_cpu_per_sim);
    mean.y.push_back(f.bw_mean / 1000.0);
    max.y.push_back(f.bw_max / 1000.0);
  }
  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='920' height='300' "
         "font-family='sans-serif'>\n<rect width='920' height='300' fill='white'/>\n";
  Panel(svg, 0, "Real-time factor", robots, {rtf, ceiling}, 2.0, "target 2x at 20 robots");
  Panel(svg, 305, "CPU", robots, {all, node}, std::nullopt, "");
  Panel(svg, 610, "DDS bandwidth per robot", robots, {mean, max}, kBandwidthLimit / 1000.0,
        "limit 20 kB/s");
  svg << "<text x='460' y='292' text-anchor='middle' font-size='10' fill='#555'>" << caption
      << "</text>\n</svg>\n";
  return svg.str();
}

struct Flags {
  std::string world = "hospital_section";
  std::vector<int> robots = {1, 2, 5, 10, 20};
  double time_limit = 120.0;
  uint64_t seed = 1;
  int domain = 101;
  int gcs_port = 0;  // 0: cartomatic mission picks a free one.
  std::string out = "scale_bench_out";
  std::string svg;
  std::string json_path;
  bool station = true;
  bool check = false;
  double min_coverage = 0.0;
  double wall_cap_s = 7200.0;
  std::string caption;
  std::string replot;  // Plot the runs of this scale.json instead of running missions.
};

// Runs one mission; nullopt (and a message) when it produced no summary.
std::optional<RunFigures> RunOne(const Flags& flags, const json& world, int robots,
                                 std::string* error) {
  const fs::path out = fs::absolute(fs::path(flags.out) / ("robots_" + std::to_string(robots)));
  std::error_code ec;
  fs::remove_all(out, ec);
  fs::create_directories(out.parent_path(), ec);
  json scenario = world;
  scenario["robots"] = robots;
  scenario["speed"] = 0.0;
  scenario["seed"] = flags.seed;
  scenario["time_limit_s"] = flags.time_limit;
  scenario["strategy"] = "minpos";
  const std::string scenario_path = out.string() + "_scenario.json";
  if (Status s = io::WriteFileAtomically(scenario_path, scenario.dump(2) + "\n"); !s.ok()) {
    *error = s.ToString();
    return std::nullopt;
  }
  std::vector<std::string> argv = {BinDir() + "/cartomatic",
                                   "mission",
                                   "--scenario",
                                   scenario_path,
                                   "--out",
                                   out.string(),
                                   "--domain",
                                   std::to_string(flags.domain),
                                   "--lockstep-timeout",
                                   "60",
                                   "--startup-timeout",
                                   "600"};
  if (!flags.station) argv.push_back("--headless");
  if (flags.station && flags.gcs_port > 0) {
    argv.push_back("--gcs-port");
    argv.push_back(std::to_string(flags.gcs_port));
  }
  const std::string log = out.string() + ".log";
  RunFigures figures;
  figures.load_before = Load1();
  process::ProcessGroup group;
  Result<pid_t> pid = group.Spawn({.name = "mission", .argv = argv, .log_path = log});
  if (!pid.ok()) {
    *error = pid.status().ToString();
    return std::nullopt;
  }
  std::printf("scale_bench: %d robots on %s, %g simulated s (log %s)\n", robots,
              flags.world.c_str(), flags.time_limit, log.c_str());
  std::fflush(stdout);
  const std::optional<process::ChildExit> exit =
      group.WaitAny(std::chrono::seconds(static_cast<int64_t>(flags.wall_cap_s)));
  if (!exit) {
    group.StopAll(std::chrono::seconds(30));
    *error = "cartomatic mission did not end within " + Fmt(flags.wall_cap_s) + " wall s";
    return std::nullopt;
  }
  Result<std::string> text = io::ReadFileToString(out.string() + "/summary.json");
  if (!text.ok()) {
    *error = exit->ToString() + ", no summary.json (see " + log + ")";
    return std::nullopt;
  }
  const json summary = json::parse(*text, nullptr, false);
  if (summary.is_discarded()) {
    *error = "summary.json of " + out.string() + " is not JSON";
    return std::nullopt;
  }
  const double load_before = figures.load_before;
  figures = Figures(robots, summary, out);
  figures.load_before = load_before;
  figures.load_after = Load1();
  if (!exit->clean() && figures.failure.empty()) figures.failure = exit->ToString();
  return figures;
}

int Main(int argc, char** argv) {
  Flags flags;
  CLI::App app{"Whole missions against robot count (issue 17 §4)"};
  app.add_option("--world", flags.world, "hospital_section, hospital_floor or small")
      ->capture_default_str();
  app.add_option("--robots", flags.robots, "Robot counts, ascending")->delimiter(',');
  app.add_option("--time-limit", flags.time_limit, "Simulated seconds per mission")
      ->check(CLI::Range(5.0, 86400.0))
      ->capture_default_str();
  app.add_option("--seed", flags.seed, "Simulator seed")->capture_default_str();
  app.add_option("--domain", flags.domain, "DDS domain")->capture_default_str();
  app.add_option("--gcs-port", flags.gcs_port, "Ground station port (default: a free one)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--out", flags.out, "Output folder")->capture_default_str();
  app.add_option("--svg", flags.svg, "Write the plot here");
  app.add_option("--json", flags.json_path, "Write the figures here (default OUT/scale.json)");
  app.add_flag("!--no-station", flags.station, "Without the ground station (--headless)");
  app.add_flag("--check", flags.check, "Fail unless every mission meets the checks");
  app.add_option("--min-coverage", flags.min_coverage, "--check: coverage at least (0..1)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--wall-cap", flags.wall_cap_s, "Wall seconds a mission may take")
      ->check(CLI::PositiveNumber);
  app.add_option("--caption", flags.caption, "Caption under the plot");
  app.add_option("--replot", flags.replot, "Plot the runs of this JSON (no missions; with --svg)")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  if (flags.robots.empty() || !std::is_sorted(flags.robots.begin(), flags.robots.end()) ||
      flags.robots.front() < 1) {
    std::fprintf(stderr, "scale_bench: --robots must be ascending counts >= 1\n");
    return 2;
  }
  std::string error;
  const std::optional<json> world = World(flags.world, &error);
  if (!world) {
    std::fprintf(stderr, "scale_bench: %s\n", error.c_str());
    return flags.world == "hospital_section" ? 77 : 2;
  }
  std::vector<RunFigures> runs;
  std::vector<std::string> problems;
  json all = json::array();
  if (!flags.replot.empty()) {
    Result<std::string> text = io::ReadFileToString(flags.replot);
    const json doc = text.ok() ? json::parse(*text, nullptr, false) : json();
    if (!doc.is_object() || !doc.contains("runs") || !doc["runs"].is_array() || flags.svg.empty()) {
      std::fprintf(stderr, "scale_bench: --replot %s: %s\n", flags.replot.c_str(),
                   flags.svg.empty() ? "needs --svg" : "not a scale_bench JSON with \"runs\"");
      return 2;
    }
    flags.robots.clear();
    for (const json& r : doc["runs"]) {
      runs.push_back(FromJson(r));
      flags.robots.push_back(runs.back().robots);
    }
  }
  for (int robots : flags.replot.empty() ? flags.robots : std::vector<int>{}) {
    std::optional<RunFigures> f = RunOne(flags, *world, robots, &error);
    if (!f) {
      problems.push_back(std::to_string(robots) + " robots: " + error);
      std::fprintf(stderr, "scale_bench: %s\n", problems.back().c_str());
      continue;
    }
    runs.push_back(*f);
    all.push_back(ToJson(*f));
    std::printf("%s\n", all.back().dump().c_str());
    std::fflush(stdout);
    const std::string who = std::to_string(robots) + " robots: ";
    if (!f->failure.empty()) problems.push_back(who + "failed: " + f->failure);
    if (f->rtf <= 0.0) problems.push_back(who + "no real-time factor");
    if (f->bw_max > kBandwidthLimit) {
      problems.push_back(who + "bandwidth " + Fmt(f->bw_max) + " B/s per robot > 20 kB/s");
    }
    if (f->coverage < flags.min_coverage) {
      problems.push_back(who + "coverage " + Fmt(f->coverage) + " < " + Fmt(flags.min_coverage));
    }
  }
  const std::string json_path =
      flags.json_path.empty() ? flags.out + "/scale.json" : flags.json_path;
  const json doc = {{"world", flags.world},
                    {"time_limit_s", flags.time_limit},
                    {"station", flags.station},
                    {"runs", all}};
  if (!flags.replot.empty()) {
    // The figures are the replotted file's: nothing new to write.
  } else if (Status s = io::WriteFileAtomically(json_path, doc.dump(2) + "\n"); !s.ok()) {
    problems.push_back(s.ToString());
  }
  if (!flags.svg.empty()) {
    const std::string caption = flags.caption.empty()
                                    ? flags.world + ", lockstep, " + Fmt(flags.time_limit) +
                                          " simulated s per mission" +
                                          (flags.station ? ", with the ground station" : "")
                                    : flags.caption;
    const std::string svg = PlotSvg(runs, caption);
    if (Status s = io::WriteFileAtomically(flags.svg, svg); !s.ok()) {
      problems.push_back(s.ToString());
    } else {
      size_t points = 0;
      for (size_t at = svg.find("class='point'"); at != std::string::npos;
           at = svg.find("class='point'", at + 1)) {
        ++points;
      }
      std::printf("scale_bench: wrote %s (%zu points)\n", flags.svg.c_str(), points);
      if (points != 6 * runs.size() || runs.size() != flags.robots.size()) {
        problems.push_back("the plot holds " + std::to_string(points) + " points for " +
                           std::to_string(flags.robots.size()) + " robot counts");
      }
    }
  }
  for (const std::string& p : problems) std::fprintf(stderr, "scale_bench: %s\n", p.c_str());
  if (flags.check && !problems.empty()) return 1;
  return 0;
}

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) { return cartomatic::bench::Main(argc, argv); }
