// `cartomatic-sim`: the MiniRex world simulator.
//
//   cartomatic-sim wander --map MAP.yaml --robots 5 --duration 60 --headless --out DIR
//
//   cartomatic-sim run --scenario FILE [--map MAP.yaml --robots N --speed X --seed S]
//                      [--domain D] [--duration SIM_SECONDS] [--stats FILE.json]
//
// `wander` drives every robot with the scripted wander controller (no SLAM, no
// DDS) and writes the world with each robot's path (world.png) and a summary.
// `run` is the simulator behind the DDS sensor topics (sim_dds_runner.h,
// docs/simulator.md). A bad scenario, map or flag exits with code 2.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "robot/apps/map_loading.h"
#include "robot/sim/building_generator.h"
#include "robot/sim/real_time_pacer.h"
#include "robot/sim/render.h"
#include "robot/sim/simulator.h"
#include "robot/sim/wander.h"
#include "robot/sim_dds/scenario_loading.h"
#include "robot/sim_dds/sim_dds_runner.h"
#include "shared/core/exit_codes.h"
#include "shared/dds/participant.h"
#include "shared/io/file_util.h"
#include "shared/io/image_codec.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::apps {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

struct WanderFlags {
  std::string map;
  int generate_building = 0;  // Rooms; 0 = use --map.
  int robots = 5;
  double duration = 60.0;  // Simulated seconds.
  double speed = 0.0;      // Real-time factor; 0 = as fast as possible.
  bool headless = false;
  uint64_t seed = 1;
  std::string out = "out/demo";
  double record_period = 0.1;  // Path sampling (simulated s).
};

int Fail(const Status& s) {
  std::fprintf(stderr, "cartomatic-sim: error: %s\n", s.ToString().c_str());
  return ExitCodeFor(s);
}

int RunWander(const WanderFlags& flags) {
  // World: a floor plan, or a generated building.
  Grid2D<uint8_t> occupancy;
  std::optional<Eigen::Vector2d> start_near;
  std::string source;
  if (flags.generate_building > 0) {
    sim::BuildingOptions b;
    b.rooms = flags.generate_building;
    b.seed = flags.seed;
    sim::Building building = sim::GenerateBuilding(b);
    occupancy = std::move(building.occupancy);
    start_near = building.start;
    source =
        "generated building, " + std::to_string(b.rooms) + " rooms, seed " + std::to_string(b.seed);
  } else {
    Result<Grid2D<uint8_t>> loaded = LoadOccupancy(flags.map);
    if (!loaded.ok()) return Fail(loaded.status());
    occupancy = std::move(loaded).value();
    source = flags.map;
  }
  sim::World world(std::move(occupancy));
  Result<std::vector<Pose2>> starts =
      start_near ? world.StartArea(flags.robots, *start_near) : world.StartArea(flags.robots);
  if (!starts.ok()) return Fail(starts.status().WithContext("placing the start area"));

  sim::SimulatorOptions sim_options;
  sim_options.seed = flags.seed;
  sim::Simulator sim(std::move(world), sim_options);
  std::vector<sim::WanderController> controllers;
  std::vector<std::vector<Pose2>> paths(flags.robots);
  std::vector<int> bumps(flags.robots, 0);
  std::vector<bool> was_pressed(flags.robots, false);
  for (int r = 0; r < flags.robots; ++r) {
    Result<int> id = sim.AddRobot((*starts)[r]);
    if (!id.ok()) return Fail(id.status());
    sim::WanderOptions w;
    w.seed = flags.seed * 1000 + r;
    w.max_track_speed = sim_options.body.max_track_speed;
    controllers.emplace_back(w);
    paths[r].push_back((*starts)[r]);
  }

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::fprintf(stderr, "cartomatic-sim: %d robots in %s, %.0f simulated s%s\n", flags.robots,
               source.c_str(), flags.duration, flags.speed > 0 ? "" : ", as fast as possible");

  const Duration control_period = std::chrono::milliseconds(25);  // 40 Hz, the LIDAR rate.
  const Time end = TimeFromSeconds(flags.duration);
  const auto wall_start = std::chrono::steady_clock::now();
  std::optional<sim::RealTimePacer> pacer;
  if (flags.speed > 0) pacer.emplace(flags.speed);
  Time next_record = TimeFromSeconds(flags.record_period);
  double next_progress = 10.0;
  while (sim.now() < end && !g_stop.load()) {
    sim.Step(control_period);
    for (int r = 0; r < flags.robots; ++r) {
      const LaserScan* latest = nullptr;
      std::vector<sim::SensorEvent> events = sim.TakeEvents(r);
      for (const sim::SensorEvent& e : events) {
        if (const auto* scan = std::get_if<LaserScan>(&e.reading)) latest = scan;
      }
      const bool pressed = sim.BumperPressed(r);
      if (pressed && !was_pressed[r]) ++bumps[r];
      was_pressed[r] = pressed;
      if (latest) {
        const sim::TrackSpeeds cmd = controllers[r].Update(*latest, pressed);
        sim.SetTrackCommand(r, cmd.left, cmd.right, sim.now());
      }
    }
    if (sim.now() >= next_record) {
      for (int r = 0; r < flags.robots; ++r) paths[r].push_back(sim.TruePose(r));
      next_record += FromSeconds(flags.record_period);
    }
    if (ToSeconds(sim.now()) >= next_progress) {
      std::fprintf(stderr, "  %.0f / %.0f s simulated\n", ToSeconds(sim.now()), flags.duration);
      next_progress += 10.0;
    }
    if (pacer) {
      const Duration wall =
          std::chrono::duration_cast<Duration>(std::chrono::steady_clock::now() - wall_start);
      std::this_thread::sleep_for(pacer->SleepFor(sim.now().time_since_epoch(), wall));
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  // Outputs.
  std::error_code ec;
  std::filesystem::create_directories(flags.out, ec);
  if (ec) return Fail(UnavailableError("cannot create " + flags.out + ": " + ec.message()));
  std::vector<Pose2> finals;
  nlohmann::json robots = nlohmann::json::array();
  for (int r = 0; r < flags.robots; ++r) {
    finals.push_back(sim.TruePose(r));
    paths[r].push_back(finals.back());
    robots.push_back({{"robot", r},
                      {"start", {(*starts)[r].x(), (*starts)[r].y(), (*starts)[r].theta()}},
                      {"final", {finals[r].x(), finals[r].y(), finals[r].theta()}},
                      {"distance_m", sim.DistanceTravelled(r)},
                      {"bumper_events", bumps[r]},
                      {"battery_soc", sim.BatteryOf(r).state_of_charge()}});
  }
  sim::RenderOptions render;
  render.pixels_per_cell = sim.world().limits().width() < 1500 ? 2 : 1;
  render.path_thickness = 2;
  const cv::Mat image = sim::RenderWorld(sim.world(), paths, finals, render);
  const std::string png = flags.out + "/world.png";
  const Result<std::string> bytes = io::EncodePng8(image.cols, image.rows, image.channels(),
                                                   image.data, image.step[0], io::PixelOrder::kBgr);
  if (!bytes.ok()) return Fail(bytes.status().WithContext("encoding " + png));
  if (Status s = io::WriteFileAtomically(png, *bytes); !s.ok()) return Fail(s);
  const nlohmann::json summary = {
      {"world", source},
      {"robots", robots},
      {"simulated_s", ToSeconds(sim.now())},
      {"wall_s", wall_s},
      {"real_time_factor", wall_s > 0 ? ToSeconds(sim.now()) / wall_s : 0.0},
      {"seed", flags.seed},
      {"interrupted", g_stop.load()},
      {"dropped_events", sim.dropped_events()},
  };
  if (Status s = io::WriteFileAtomically(flags.out + "/summary.json", summary.dump(2) + "\n");
      !s.ok()) {
    return Fail(s);
  }
  std::fprintf(stderr, "cartomatic-sim: %.1f simulated s in %.1f wall s (%.1fx real time)\n",
               ToSeconds(sim.now()), wall_s, wall_s > 0 ? ToSeconds(sim.now()) / wall_s : 0.0);
  std::printf("%s\n%s/summary.json\n", png.c_str(), flags.out.c_str());
  return 0;
}

struct RunFlags {
  std::string scenario;
  std::string map;
  std::optional<int> robots;
  std::optional<double> speed;
  std::optional<uint64_t> seed;
  std::optional<int> domain;
  std::optional<double> duration;  // Simulated seconds.
  std::string stats;
  double lockstep_timeout = 2.0;  // Wall seconds.
  std::optional<int> wait_robots;
  double attach_timeout = 60.0;  // Wall seconds.
  bool mission_holds = false;    // Issue 17 §3.
};

// A bad scenario, map or flag: the message and exit code 2.
int BadInput(const Status& s) {
  std::fprintf(stderr, "cartomatic-sim run: %s\n", s.ToString().c_str());
  return 2;
}

// The scenario file (or the defaults) with the command-line overrides, checked
// by the same parser.
Result<sim::Scenario> ScenarioFromFlags(const RunFlags& flags) {
  sim_dds::ScenarioOverrides o;
  o.scenario_file = flags.scenario;
  o.map = flags.map;
  o.robots = flags.robots;
  o.speed = flags.speed;
  o.seed = flags.seed;
  o.drop_mismatched_starts = false;  // The simulator runs what it is given.
  return sim_dds::ScenarioWithOverrides(o);
}

int Run(const RunFlags& flags) {
  process::ShutdownSignal shutdown;  // Early, so that an early Ctrl-C is not lost.
  Result<sim::Scenario> scenario = ScenarioFromFlags(flags);
  if (!scenario.ok()) return BadInput(scenario.status());
  uint32_t domain = 0;
  if (flags.domain) {
    domain = static_cast<uint32_t>(*flags.domain);
  } else {
    Result<uint32_t> env = dds::DomainIdFromEnvironment();
    if (!env.ok()) return BadInput(env.status());
    domain = *env;
  }
  Result<sim_dds::LoadedScenario> world = sim_dds::LoadScenarioWorld(*scenario);
  if (!world.ok()) return BadInput(world.status());

  sim_dds::SimRunOptions options;
  options.domain_id = domain;
  if (flags.duration) options.duration = FromSeconds(*flags.duration);
  options.lockstep_timeout =
      std::chrono::milliseconds(static_cast<int64_t>(flags.lockstep_timeout * 1000.0));
  options.attach_timeout =
      std::chrono::milliseconds(static_cast<int64_t>(flags.attach_timeout * 1000.0));
  options.wait_robots = flags.wait_robots.value_or(-1);
  options.mission_holds = flags.mission_holds;
  Result<std::unique_ptr<sim_dds::SimDdsRunner>> runner =
      sim_dds::SimDdsRunner::Create(std::move(world).value(), options, &shutdown);
  if (!runner.ok()) {
    std::fprintf(stderr, "cartomatic-sim run: %s\n", runner.status().ToString().c_str());
    return 1;
  }
  const Status run = (*runner)->Run();
  int code = 0;
  if (!run.ok()) {
    std::fprintf(stderr, "cartomatic-sim run: %s\n", run.ToString().c_str());
    code = 1;
  }
  if (!flags.stats.empty()) {
    if (Status s = io::WriteFileAtomically(flags.stats, (*runner)->Stats().dump(2) + "\n");
        !s.ok()) {
      std::fprintf(stderr, "cartomatic-sim run: %s\n", s.ToString().c_str());
      code = 1;
    }
  }
  return code;
}

}  // namespace
}  // namespace cartomatic::apps

int main(int argc, char** argv) {
  using namespace cartomatic::apps;
  CLI::App app{"Cart-O-matic world simulator (MiniRex robots and their sensors)"};
  app.require_subcommand(1);
  WanderFlags flags;
  CLI::App* wander = app.add_subcommand("wander", "Robots drive a scripted wander; writes a PNG");
  auto* map = wander->add_option("--map", flags.map, "ROS map YAML of the floor plan");
  auto* gen = wander->add_option("--generate-building", flags.generate_building,
                                 "Use a generated building with this many rooms instead");
  map->excludes(gen);
  wander->add_option("--robots", flags.robots, "Number of robots")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  wander->add_option("--duration", flags.duration, "Simulated seconds")
      ->check(CLI::Range(0.1, 86400.0))
      ->capture_default_str();
  wander->add_option("--speed", flags.speed, "Real-time factor (0 = as fast as possible)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  wander->add_flag("--headless", flags.headless, "No display (the only mode today)");
  wander->add_option("--seed", flags.seed, "Seed of every random stream")->capture_default_str();
  wander->add_option("--out", flags.out, "Output folder")->capture_default_str();

  RunFlags run_flags;
  CLI::App* run = app.add_subcommand("run", "The simulator on DDS (sensor topics, TrackCommand)");
  run->add_option("--scenario", run_flags.scenario, "Scenario file (.json, .yaml or .yml)");
  run->add_option("--map", run_flags.map, "ROS map YAML instead of the scenario's floor plan");
  run->add_option("--robots", run_flags.robots, "Number of robots")
      ->check(CLI::Range(1, cartomatic::sim::kMaxScenarioRobots));
  run->add_option("--speed", run_flags.speed, "Real-time factor; 0 = lockstep")
      ->check(CLI::Range(0.0, 1000.0));
  run->add_option("--seed", run_flags.seed, "Seed of the simulator's random streams");
  run->add_option("--domain", run_flags.domain, "DDS domain (default $CARTOMATIC_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0, static_cast<int>(cartomatic::dds::kMaxDomainId)));
  run->add_option("--duration", run_flags.duration,
                  "Simulated seconds to run (default: the scenario's time limit)")
      ->check(CLI::Range(0.001, 86400.0));
  run->add_option("--stats", run_flags.stats, "Write run statistics (JSON) here at exit");
  run->add_option("--lockstep-timeout", run_flags.lockstep_timeout,
                  "Wall seconds an attached robot has to answer a SimClock")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  run->add_option("--wait-robots", run_flags.wait_robots,
                  "Robots to wait for at t = 0 (default: all in lockstep, 0 in free run)")
      ->check(CLI::Range(0, cartomatic::sim::kMaxScenarioRobots));
  run->add_option("--attach-timeout", run_flags.attach_timeout,
                  "Wall seconds to wait for them before running with whoever is attached")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();

  // Issue 17 §3: reproducible lockstep missions (cartomatic mission passes it).
  run->add_flag("--mission-holds", run_flags.mission_holds,
                "Lockstep: also hold at t = 0 until the mission's start command (within "
                "--attach-timeout), and hold 0.5 s after every robot reported a final mode, so "
                "a mission starts and ends at the same simulated times on every run");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; a bad flag is a bad input: code 2.
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (run->parsed()) return Run(run_flags);
  if (flags.map.empty() && flags.generate_building == 0) {
    std::fprintf(stderr, "cartomatic-sim wander: give --map MAP.yaml or --generate-building N\n");
    return 2;
  }
  return RunWander(flags);
}
