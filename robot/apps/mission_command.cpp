// `cartomatic mission`: a whole headless mission (docs/operations.md, "Missions").
//
//   cartomatic mission --map MAP.yaml --robots 5 --headless --out DIR
//   cartomatic mission --scenario FILE [--robots N] [--strategy S] [--speed X] --out DIR
//
// Flags -> resolved scenario (scenario_loading.h) -> RunMission
// (mission_runner.h), which launches the simulator and the nodes.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "robot/apps/commands.h"
#include "robot/apps/mission_runner.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/dds/fault_config.h"
#include "shared/dds/participant.h"
#include "shared/io/file_util.h"
#include "shared/io/text_fields.h"

namespace cartomatic::apps {
namespace {

struct MissionFlags {
  std::string scenario;
  std::string map;
  std::optional<int> generate_building;  // Rooms.
  std::optional<int> robots;
  std::optional<std::string> strategy;
  std::optional<double> speed;
  std::optional<uint64_t> seed;
  std::optional<double> time_limit;  // Simulated seconds.
  std::optional<int> domain;
  bool headless = false;
  int gcs_port = 0;
  std::vector<std::string> allow_origins;  // gcs-server --allow-origin, passed through.
  std::string gcs_bind = "127.0.0.1";
  bool operator_start = false;
  bool stay = false;
  std::string record;                  // Issue 19 §2: mission.mcap to this file.
  std::string kill_robot_after;        // "K:SECONDS"
  std::string station_outage;          // "AT:FOR"
  std::string cut_robot;               // "R:AT:FOR"
  std::optional<double> dds_loss;      // Percent of packets lost
  std::optional<double> station_late;  // AT (simulated seconds)
  std::string bin_dir;
  std::string start;          // Issue 17 §6: "X,Y[,THETA]", the start area's centre.
  std::string sim_wrapper;    // Issue 17 §5: words before the simulator's command line.
  std::string robot_wrapper;  // ...and before each node's ("{robot}" = its id).
  MissionRunOptions run;
  double coverage_period = 2.0;
  double progress_period = 10.0;
};

// The scenario file (or the defaults) with the command-line overrides, checked
// by the scenario parser itself.
Result<sim::Scenario> ScenarioFromFlags(const MissionFlags& flags) {
  return sim_dds::ScenarioWithOverrides(
      sim_dds::ScenarioOverrides{flags.scenario, flags.map, flags.generate_building, flags.robots,
                                 flags.strategy, flags.speed, flags.seed, flags.time_limit});
}

Result<std::pair<int, double>> ParseKill(const std::string& text, int robots) {
  const size_t colon = text.find(':');
  const std::optional<int64_t> robot =
      colon == std::string::npos ? std::nullopt : io::ParseInt(text.substr(0, colon));
  const std::optional<double> seconds =
      colon == std::string::npos ? std::nullopt : io::ParseDouble(text.substr(colon + 1));
  if (!robot || !seconds || *robot < 0 || *robot >= robots || *seconds < 0) {
    return InvalidArgumentError("--kill-robot-after '" + text +
                                "': expected ROBOT:SECONDS with ROBOT in 0.." +
                                std::to_string(robots - 1));
  }
  return std::make_pair(static_cast<int>(*robot), *seconds);
}

// Issue 17 §6: --start X,Y[,THETA] (m, m, rad) as the scenario's start_near
// and start_heading; the simulator's checks (ResolveStarts) then say whether
// the robots fit there.
Status ApplyStartFlag(const std::string& text, sim::Scenario& scenario) {
  std::vector<double> values;
  size_t from = 0;
  while (from <= text.size()) {
    const size_t comma = std::min(text.find(',', from), text.size());
    const std::optional<double> v = io::ParseDouble(text.substr(from, comma - from));
    if (!v || !std::isfinite(*v)) {
      values.clear();
      break;
    }
    values.push_back(*v);
    from = comma + 1;
  }
  if (values.size() != 2 && values.size() != 3) {
    return InvalidArgumentError("--start '" + text +
                                "': expected X,Y or X,Y,THETA (metres in the floor plan's frame, "
                                "radians), e.g. --start 3.5,8,1.57");
  }
  if (!scenario.starts.empty()) {
    return InvalidArgumentError("--start '" + text +
                                "': the scenario already gives every robot's start (its `starts`)");
  }
  if (values.size() == 3 && std::abs(values[2]) > 10.0) {
    return InvalidArgumentError("--start '" + text + "': THETA must be in -10..10 rad");
  }
  scenario.start_near = Eigen::Vector2d(values[0], values[1]);
  if (values.size() == 3) scenario.start_heading = values[2];
  return Status::Ok();
}

// "ip netns exec carto_sim" -> {"ip", "netns", "exec", "carto_sim"}.
std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  for (const char c : text) {
    if (c == ' ' || c == '\t') {
      if (!word.empty()) words.push_back(std::move(word));
      word.clear();
    } else {
      word.push_back(c);
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

// The folder of the running executable (cartomatic-sim and minirex-node sit beside it).
std::string OwnFolder() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

int RunMissionCommand(MissionFlags& flags) {
  Result<sim::Scenario> scenario = ScenarioFromFlags(flags);
  if (!scenario.ok()) return ReportError(scenario.status());
  if (!flags.start.empty()) {
    if (Status s = ApplyStartFlag(flags.start, *scenario); !s.ok()) return ReportError(s);
  }
  Result<sim_dds::LoadedScenario> world = sim_dds::LoadScenarioWorld(*scenario);
  if (!world.ok()) return ReportError(world.status());

  MissionRunOptions& run = flags.run;
  if (flags.domain) {
    run.domain = static_cast<uint32_t>(*flags.domain);
  } else if (const char* env = std::getenv("CARTOMATIC_DDS_DOMAIN"); env && *env) {
    Result<uint32_t> d = dds::DomainIdFromEnvironment();
    if (!d.ok()) return ReportError(d.status());
    run.domain = *d;
  } else {
    // A free-ish id of its own so that two missions on one machine do not
    // meet: 1..39 (tests use 40..94, 0 is everyone's default).
    run.domain = 1 + static_cast<uint32_t>(getpid() % 39);
  }
  if (!flags.kill_robot_after.empty()) {
    Result<std::pair<int, double>> kill = ParseKill(flags.kill_robot_after, scenario->robots);
    if (!kill.ok()) return ReportError(kill.status());
    run.kill_robot_after = *kill;
  }
  if (!flags.station_outage.empty()) {
    const std::string& text = flags.station_outage;
    const size_t colon = text.find(':');
    const std::optional<double> at =
        colon == std::string::npos ? std::nullopt : io::ParseDouble(text.substr(0, colon));
    const std::optional<double> down =
        colon == std::string::npos ? std::nullopt : io::ParseDouble(text.substr(colon + 1));
    if (!at || !down || *at < 0 || *down < 0 || flags.headless) {
      return ReportError(InvalidArgumentError(
          "--station-outage '" + text +
          "': expected AT:FOR (simulated seconds, >= 0), with a ground station (not --headless)"));
    }
    run.station_outage = std::make_pair(*at, *down);
  }
  if (!flags.cut_robot.empty()) {
    // R:AT:FOR: robot R's radio off for FOR simulated seconds, AT after the start.
    const std::string& text = flags.cut_robot;
    const size_t c1 = text.find(':');
    const size_t c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
    const std::optional<int64_t> robot =
        c1 == std::string::npos ? std::nullopt : io::ParseInt(text.substr(0, c1));
    const std::optional<double> at =
        c2 == std::string::npos ? std::nullopt : io::ParseDouble(text.substr(c1 + 1, c2 - c1 - 1));
    const std::optional<double> off =
        c2 == std::string::npos ? std::nullopt : io::ParseDouble(text.substr(c2 + 1));
    if (!robot || !at || !off || *robot < 0 || *robot >= scenario->robots || !std::isfinite(*at) ||
        !std::isfinite(*off) || *at < 0 || *off <= 0 || *at + *off > 86400) {
      return ReportError(InvalidArgumentError(
          "--cut-robot '" + text + "': expected ROBOT:AT:FOR with ROBOT in 0.." +
          std::to_string(scenario->robots - 1) + ", AT >= 0 and FOR > 0 simulated seconds"));
    }
    run.radio_cut = std::make_tuple(static_cast<int>(*robot), *at, *off);
  }
  if (flags.dds_loss) {
    if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') {
      return ReportError(InvalidArgumentError(
          "--dds-loss: CYCLONEDDS_URI is set; the loss configuration would replace it (unset it)"));
    }
    Result<std::string> xml = dds::LossyLoopbackXml(*flags.dds_loss);
    if (!xml.ok()) return ReportError(xml.status().WithContext("--dds-loss"));
    std::error_code ec;
    std::filesystem::create_directories(run.out_dir, ec);
    const std::string path =
        std::filesystem::absolute(run.out_dir + "/cyclonedds_loss.xml", ec).string();
    if (Status s = io::WriteFileAtomically(path, *xml); !s.ok()) return ReportError(s);
    // The fleet's processes (this one, the nodes and the station) inherit
    // it; the simulator, whose topics stand for the on-board links of a real
    // robot (sensors, clock), gets the same settings without the loss.
    ::setenv("CYCLONEDDS_URI", ("file://" + path).c_str(), 1);
    const std::string onboard =
        std::filesystem::absolute(run.out_dir + "/cyclonedds_onboard.xml", ec).string();
    if (Status s = io::WriteFileAtomically(onboard, dds::OnBoardLoopbackXml()); !s.ok()) {
      return ReportError(s);
    }
    run.sim_cyclonedds_uri = "file://" + onboard;
    run.dds_loss_percent = *flags.dds_loss;
    std::fprintf(stderr,
                 "cartomatic mission: DDS packet loss %.3g %% on the fleet links (%s); none on "
                 "the simulator's on-board links (%s)\n",
                 *flags.dds_loss, path.c_str(), onboard.c_str());
  }
  if (run.kill_station_at && (flags.headless || !flags.station_outage.empty())) {
    return ReportError(InvalidArgumentError(
        "--kill-station-at needs a ground station (not --headless) and not --station-outage"));
  }
  if (flags.station_late) {
    if (*flags.station_late < 0 || flags.headless || !flags.station_outage.empty() ||
        flags.operator_start) {
      return ReportError(InvalidArgumentError(
          "--station-late " + std::to_string(*flags.station_late) +
          ": expected simulated seconds >= 0, with a ground station (not --headless), and "
          "neither --station-outage nor --operator (the runner itself starts the mission)"));
    }
    run.station_late = *flags.station_late;
  }
  run.sim_wrapper = Words(flags.sim_wrapper);
  run.robot_wrapper = Words(flags.robot_wrapper);
  if (!flags.sim_wrapper.empty() && run.sim_wrapper.empty()) {
    return ReportError(InvalidArgumentError("--sim-wrapper: no command given"));
  }
  if (!flags.robot_wrapper.empty() && run.robot_wrapper.empty()) {
    return ReportError(InvalidArgumentError("--robot-wrapper: no command given"));
  }
  run.bin_dir = flags.bin_dir.empty() ? OwnFolder() : flags.bin_dir;
  for (const char* program : {"cartomatic-sim", "minirex-node", "gcs-server"}) {
    if (flags.headless && std::string_view(program) == "gcs-server") continue;
    const std::string path = run.bin_dir + "/" + program;
    if (access(path.c_str(), X_OK) != 0) {
      return ReportError(NotFoundError(path + " not found or not executable (build it, or pass "
                                              "--bin-dir)"));
    }
  }
  if (!run.node_config.empty() && !std::filesystem::exists(run.node_config)) {
    return ReportError(NotFoundError("--node-config " + run.node_config + ": no such file"));
  }
  if (!run.node_config.empty()) run.node_config = std::filesystem::absolute(run.node_config);
  if (!run.station_config.empty() && !std::filesystem::exists(run.station_config)) {
    return ReportError(NotFoundError("--station-config " + run.station_config + ": no such file"));
  }
  if (!run.station_config.empty()) {
    run.station_config = std::filesystem::absolute(run.station_config);
  }
  run.out_dir = std::filesystem::absolute(run.out_dir).lexically_normal().string();
  run.coverage_period = FromSeconds(flags.coverage_period);
  run.progress_period = FromSeconds(flags.progress_period);
  run.gcs = !flags.headless;
  run.gcs_port = static_cast<uint16_t>(flags.gcs_port);
  run.gcs_bind = flags.gcs_bind;
  run.operator_start = flags.operator_start;
  run.stay_after = flags.operator_start || flags.stay;
  run.record_path = flags.record;
  if (!run.record_path.empty() && !run.gcs) {
    return ReportError(
        InvalidArgumentError("--record " + run.record_path +
                             ": the recording is the ground station's (drop --headless)"));
  }
  if (run.operator_start && !run.gcs) {
    return ReportError(
        InvalidArgumentError("--operator needs the ground station (drop --headless)"));
  }
  // Issue 19: the Origin gcs-server accepts WebSocket upgrades from besides
  // its own (the Foxglove web app); checked here as gcs-server checks it, so
  // that a typo fails before any process starts.
  for (const std::string& origin : flags.allow_origins) {
    if (!run.gcs) {
      return ReportError(
          InvalidArgumentError("--allow-origin needs the ground station (drop --headless)"));
    }
    const bool scheme = origin.starts_with("http://") || origin.starts_with("https://");
    if (!scheme || origin.back() == '/' || origin.find_first_of(" ,") != std::string::npos) {
      return ReportError(InvalidArgumentError(
          "--allow-origin '" + origin.substr(0, 80) +
          "': expected an origin such as https://app.foxglove.dev (scheme and host, no path or "
          "trailing slash)"));
    }
  }
  run.gcs_allow_origins = flags.allow_origins;
  return RunMission(*world, run);
}

}  // namespace

void AddMissionCommand(CLI::App& app, CommandRunner& runner) {
  auto flags = std::make_shared<MissionFlags>();
  CLI::App* cmd = app.add_subcommand(
      "mission", "Run a whole mission: the simulator and N robot nodes as processes");
  auto* scenario =
      cmd->add_option("--scenario", flags->scenario, "Scenario file (.json, .yaml or .yml)");
  auto* map = cmd->add_option("--map", flags->map, "ROS map YAML of the floor plan");
  auto* gen = cmd->add_option("--generate-building", flags->generate_building,
                              "A generated building with this many rooms")
                  ->check(CLI::Range(1, 64));
  map->excludes(gen);
  scenario->excludes(map);
  cmd->add_option("--robots", flags->robots, "Number of robots")
      ->check(CLI::Range(1, sim::kMaxScenarioRobots));
  cmd->add_option("--start", flags->start,
                  "Centre of the robots' start area X,Y[,THETA] (m, m, rad; default: the most "
                  "open point inside the building, docs/operations.md \"Where the robots start\")");
  cmd->add_option("--strategy", flags->strategy,
                  "Frontier allocation: minpos, nearest, greedy, hungarian");
  cmd->add_option("--speed", flags->speed, "Real-time factor; 0 = lockstep")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--seed", flags->seed, "Seed of the simulator (and of a generated building)");
  cmd->add_option("--time-limit", flags->time_limit,
                  "Mission time limit in simulated seconds (default: the scenario's, 1800)")
      ->check(CLI::Range(1.0, 86400.0));
  cmd->add_flag("--headless", flags->headless,
                "No ground station: the runner starts the mission over DDS itself");
  cmd->add_option("--gcs-port", flags->gcs_port, "Ground station port (default: a free one)")
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--gcs-bind", flags->gcs_bind, "Ground station address (default 127.0.0.1)");
  cmd->add_option("--allow-origin", flags->allow_origins,
                  "Passed to gcs-server: also accept WebSocket upgrades (/api/v1/live, "
                  "/foxglove) from this Origin, e.g. https://app.foxglove.dev (repeatable)");
  cmd->add_flag("--operator", flags->operator_start,
                "Wait for the operator to start the mission from the dashboard; stay up after it");
  cmd->add_flag("--stay", flags->stay, "After the mission, keep everything up until Ctrl-C");
  cmd->add_option("--record", flags->record,
                  "Write the mission as an MCAP recording (the station's mission.mcap) to FILE");
  cmd->add_option("--out", flags->run.out_dir, "Output folder")->required();
  cmd->add_option("--domain", flags->domain,
                  "DDS domain id (default: $CARTOMATIC_DDS_DOMAIN, else 1 + pid % 39)")
      ->check(CLI::Range(0, static_cast<int>(dds::kMaxDomainId)));
  cmd->add_option("--node-config", flags->run.node_config, "minirex-node --config file (JSON)");
  cmd->add_option("--station-config", flags->run.station_config,
                  "gcs-server --config file (JSON, docs/operations.md)");
  cmd->add_option("--lockstep-timeout", flags->run.lockstep_timeout_s,
                  "Wall seconds a node has to answer the simulator's clock")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->add_option("--startup-timeout", flags->run.startup_timeout_s,
                  "Wall seconds for every node to come up idle")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--stop-grace", flags->run.stop_grace_s,
                  "Wall seconds between SIGTERM and SIGKILL at the end")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  cmd->add_flag("--keep-going", flags->run.keep_going,
                "Start with the nodes that came up; a crashed node does not fail the exit code");
  cmd->add_option("--coverage-period", flags->coverage_period,
                  "Coverage sampling period (simulated s)")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  cmd->add_option("--progress-period", flags->progress_period, "Progress line period (simulated s)")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->add_option("--robot-radius", flags->run.robot_radius,
                  "Footprint radius for the reachable area (m)")
      ->check(CLI::Range(0.01, 2.0))
      ->capture_default_str();
  cmd->add_option("--sim-wrapper", flags->sim_wrapper,
                  "Several hosts: run the simulator behind this command, e.g. 'ip netns exec "
                  "carto_sim' (it must exec the program; docs/operations.md \"Several hosts\")");
  cmd->add_option("--robot-wrapper", flags->robot_wrapper,
                  "Several hosts: run each node behind this command, {robot} = its id, e.g. 'ip "
                  "netns exec carto_r{robot}'");
  cmd->add_option("--bin-dir", flags->bin_dir,
                  "Folder of cartomatic-sim and minirex-node (default: this program's)");
  // Test hooks (tests/mission_*test.cpp).
  cmd->add_option("--abort-after", flags->run.abort_after_s,
                  "Test: abort this many simulated seconds after the start")
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--kill-robot-after", flags->kill_robot_after,
                  "Test: SIGKILL robot K's node SECONDS (simulated) after the start: K:SECONDS");
  cmd->add_option("--cut-robot", flags->cut_robot,
                  "Fault: ROBOT:AT:FOR, that robot's radio off for FOR simulated seconds, AT "
                  "after the start (docs/operations.md \"DDS faults\")");
  cmd->add_option("--dds-loss", flags->dds_loss,
                  "Fault: percent of every process's outgoing DDS packets dropped (0..90)");
  cmd->add_option("--station-outage", flags->station_outage,
                  "Test: SIGKILL the ground station AT simulated seconds after the start and "
                  "start it again FOR seconds later: AT:FOR");
  cmd->add_option("--kill-station-at", flags->run.kill_station_at,
                  "Test: SIGKILL the ground station AT simulated seconds after the start, as "
                  "a crash (the runner restarts it)")
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--kill-sim-at", flags->run.kill_sim_at,
                  "Test: SIGKILL the simulator AT simulated seconds after the start, as a "
                  "crash (the mission ends as sim_crashed)")
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--station-late", flags->station_late,
                  "Test: start the ground station only AT simulated seconds after the start; "
                  "the runner starts the mission over DDS and the station adopts it");
  cmd->add_option("--keyframe-wait", flags->run.keyframe_wait_s,
                  "Wall seconds to wait after the mission until the station has every keyframe")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  cmd->callback([flags, &runner] { runner.Set([flags] { return RunMissionCommand(*flags); }); });
}

}  // namespace cartomatic::apps
