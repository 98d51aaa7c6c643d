// `cartomatic-sim`: the MiniRex world simulator.
//
//   cartomatic-sim wander --map MAP.yaml --robots 5 --duration 60 --headless --out DIR
//
// `wander` drives every robot with the scripted wander controller (no SLAM, no
// DDS) and writes the world with each robot's path (world.png) and a summary.
// The fleet-over-DDS mode comes with the fleet issue.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "robot/apps/map_loading.h"
#include "robot/sim/building_generator.h"
#include "robot/sim/real_time_pacer.h"
#include "robot/sim/render.h"
#include "robot/sim/simulator.h"
#include "robot/sim/wander.h"
#include "shared/io/file_util.h"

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
  return s.code() == StatusCode::kInvalidArgument ? 2 : 1;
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
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes)) return Fail(InternalError("cannot encode " + png));
  if (Status s = io::WriteFileAtomically(
          png, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      !s.ok()) {
    return Fail(s);
  }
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
  CLI11_PARSE(app, argc, argv);
  if (flags.map.empty() && flags.generate_building == 0) {
    std::fprintf(stderr, "cartomatic-sim wander: give --map MAP.yaml or --generate-building N\n");
    return 2;
  }
  return RunWander(flags);
}
