#include "robot/mission_run/fleet_launcher.h"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <thread>

#include "shared/http/http_client.h"
#include "shared/io/file_util.h"

namespace cartomatic::mission_run {
namespace {

using SteadyClock = std::chrono::steady_clock;

// utime + stime of a live process from /proc/PID/stat (seconds); nullopt once
// it is gone.
std::optional<double> ProcCpuSeconds(pid_t pid) {
  Result<std::string> text = io::ReadFileToString("/proc/" + std::to_string(pid) + "/stat");
  if (!text.ok()) return std::nullopt;
  const size_t paren = text->rfind(')');
  if (paren == std::string::npos) return std::nullopt;
  std::istringstream fields(text->substr(paren + 1));
  std::string field;
  double ticks = 0.0;
  // After "pid (comm)": field 3 is the state; utime and stime are fields 14 and 15.
  for (int index = 3; index <= 15 && (fields >> field); ++index) {
    if (index == 14 || index == 15) ticks += std::strtod(field.c_str(), nullptr);
  }
  const long hz = sysconf(_SC_CLK_TCK);
  return hz > 0 ? std::optional<double>(ticks / static_cast<double>(hz)) : std::nullopt;
}

// Peak resident set (VmHWM in /proc/PID/status, MiB) of a live process
// (issue 17 §4: memory per node); nullopt once it is gone.
std::optional<double> ProcPeakRssMib(pid_t pid) {
  Result<std::string> text = io::ReadFileToString("/proc/" + std::to_string(pid) + "/status");
  if (!text.ok()) return std::nullopt;
  const size_t at = text->find("VmHWM:");
  if (at == std::string::npos) return std::nullopt;
  const double kib = std::strtod(text->c_str() + at + 6, nullptr);  // "VmHWM:  123456 kB".
  return kib / 1024.0;
}

std::string Number(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, value);
  return buf;
}

// `argv` behind the host wrapper (FleetLaunchOptions::sim_wrapper).
std::vector<std::string> Wrapped(const std::vector<std::string>& wrapper, int robot,
                                 std::vector<std::string> argv) {
  if (wrapper.empty()) return argv;
  std::vector<std::string> out;
  out.reserve(wrapper.size() + argv.size());
  // Built by appending, not string::replace: GCC 12 warns falsely
  // (-Wstringop-overflow) on replace once a precompiled header changes inlining.
  const std::string token = "{robot}";
  const std::string id = std::to_string(robot);
  for (const std::string& word : wrapper) {
    std::string expanded;
    size_t from = 0;
    for (size_t at = word.find(token); at != std::string::npos; at = word.find(token, from)) {
      expanded.append(word, from, at - from).append(id);
      from = at + token.size();
    }
    expanded.append(word, from, std::string::npos);
    out.push_back(std::move(expanded));
  }
  out.insert(out.end(), std::make_move_iterator(argv.begin()), std::make_move_iterator(argv.end()));
  return out;
}

}  // namespace

std::string LogTail(const std::string& path, int lines) {
  Result<std::string> text = io::ReadFileToString(path, io::kMaxDataFileBytes);
  if (!text.ok() || text->empty()) return "";
  std::string s = *text;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  size_t pos = s.size();
  for (int i = 0; i < lines && pos != std::string::npos && pos > 0; ++i) {
    pos = s.rfind('\n', pos - 1);
  }
  return pos == std::string::npos ? s : s.substr(pos + 1);
}

FleetLauncher::FleetLauncher(FleetLaunchOptions options) : options_(std::move(options)) {}

Result<gcs_client::StationAddress> FleetLauncher::StartStation() {
  gcs_client::StationAddress address;
  address.host = options_.station_bind;
  if (options_.station_port != 0) {
    address.port = options_.station_port;
  } else {
    Result<uint16_t> port = http::FreeLoopbackPort();
    if (!port.ok()) {
      return UnavailableError("no free TCP port for the ground station: " +
                              port.status().message());
    }
    address.port = *port;
  }
  options_.station_port = address.port;  // A restart comes back on the same port.
  const std::string data_dir = options_.out_dir + "/gcs";
  std::vector<std::string> argv = {options_.bin_dir + "/gcs-server",
                                   "--data-dir",
                                   data_dir,
                                   "--bind",
                                   address.host,
                                   "--port",
                                   std::to_string(address.port),
                                   "--domain",
                                   std::to_string(options_.domain),
                                   "--reference-area",
                                   Number("%.3f", options_.reference_area_m2)};
  if (!options_.map_extent.empty()) {
    argv.push_back("--map-extent");
    argv.push_back(options_.map_extent);
  }
  if (!options_.floor_plan.empty()) {
    argv.push_back("--floor-plan");
    argv.push_back(options_.floor_plan);
  }
  for (const std::string& origin : options_.station_allow_origins) {
    argv.push_back("--allow-origin");
    argv.push_back(origin);
  }
  if (!options_.station_config.empty()) {
    argv.push_back("--config");
    argv.push_back(options_.station_config);
  }
  Result<ChildRecord> gcs =
      Spawn(ChildRecord::Role::kStation, -1, "gcs", std::move(argv), /*env=*/{});
  if (!gcs.ok()) return gcs.status();
  station_ = *gcs;
  const std::string log = gcs->log_path;
  // The token file appears at the server's first start; health answers once it listens.
  const auto deadline = SteadyClock::now() + options_.station_startup_timeout;
  while (SteadyClock::now() < deadline) {
    if (address.token.empty()) {
      if (Result<std::string> token = gcs_client::ReadStationToken(data_dir); token.ok()) {
        address.token = *token;
      }
    }
    if (!address.token.empty() && gcs_client::StationClient(address).Health().ok()) {
      return address;
    }
    if (const ChildRecord* exited = PollExit(/*during_mission=*/false)) {
      return UnavailableError("gcs-server exited at startup (" + exited->exit->ToString() +
                              "); see " + log + ":\n" + LogTail(log, 5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return UnavailableError("gcs-server did not answer within " +
                          Number("%g", ToSeconds(options_.station_startup_timeout)) + " s; see " +
                          log);
}

Status FleetLauncher::StartFleet() {
  const std::string domain = std::to_string(options_.domain);
  const std::vector<std::pair<std::string, std::string>> env = {{"CARTOMATIC_DDS_DOMAIN", domain}};
  std::vector<std::pair<std::string, std::string>> sim_env = env;
  if (!options_.sim_cyclonedds_uri.empty()) {
    sim_env.emplace_back("CYCLONEDDS_URI", options_.sim_cyclonedds_uri);
  }
  Result<ChildRecord> sim = Spawn(
      ChildRecord::Role::kSimulator, -1, "sim",
      Wrapped(options_.sim_wrapper, -1,
              {options_.bin_dir + "/cartomatic-sim", "run", "--scenario", options_.scenario_file,
               "--domain", domain, "--stats", options_.out_dir + "/sim_stats.json", "--duration",
               std::to_string(ToSeconds(options_.sim_duration)), "--lockstep-timeout",
               Number("%g", options_.lockstep_timeout_s),
               // Issue 17 §3: the same start and end times on every run (lockstep).
               "--mission-holds"}),
      sim_env);
  if (!sim.ok()) return sim.status();
  fleet_.push_back(*sim);

  const int robots = static_cast<int>(options_.starts.size());
  for (int r = 0; r < robots; ++r) {
    const Pose2& s = options_.starts[r];
    char start[96];
    std::snprintf(start, sizeof(start), "%.9g,%.9g,%.9g", s.x(), s.y(), s.theta());
    std::vector<std::string> argv = {options_.bin_dir + "/minirex-node",
                                     "--robot",
                                     std::to_string(r),
                                     "--start",
                                     start,
                                     "--domain",
                                     domain,
                                     "--max-robots",
                                     std::to_string(robots),
                                     "--out",
                                     options_.out_dir};
    if (!options_.node_config.empty()) {
      argv.push_back("--config");
      argv.push_back(options_.node_config);
    }
    if (options_.rgbd) argv.push_back("--rgbd");
    if (options_.radio_cut && options_.radio_cut->first == r) {
      argv.push_back("--radio-cut");
      argv.push_back(options_.radio_cut->second);
    }
    if (options_.rgbd && !options_.object_model.empty()) {  // Issue 16.
      argv.push_back("--object-model");
      argv.push_back(options_.object_model);
    }
    Result<ChildRecord> node = Spawn(ChildRecord::Role::kRobot, r, "robot_" + std::to_string(r),
                                     Wrapped(options_.robot_wrapper, r, std::move(argv)), env);
    if (!node.ok()) return node.status();
    fleet_.push_back(*node);
  }
  return Status::Ok();
}

// Starts one child with its log in out_dir/logs/NAME.log.
Result<ChildRecord> FleetLauncher::Spawn(ChildRecord::Role role, int robot, std::string name,
                                         std::vector<std::string> argv,
                                         std::vector<std::pair<std::string, std::string>> env) {
  ChildRecord c;
  c.name = std::move(name);
  c.role = role;
  c.robot = robot;
  c.log_path = options_.out_dir + "/logs/" + c.name + ".log";
  Result<pid_t> pid = group_.Spawn(
      {.name = c.name, .argv = std::move(argv), .env = std::move(env), .log_path = c.log_path});
  if (!pid.ok()) return pid.status();
  c.pid = *pid;
  return c;
}

ChildRecord* FleetLauncher::Find(const std::string& name) {
  for (ChildRecord& c : fleet_) {
    if (c.name == name) return &c;
  }
  return station_ && station_->name == name ? &*station_ : nullptr;
}

ChildRecord* FleetLauncher::Record(const process::ChildExit& exit, bool during_mission) {
  ChildRecord* c = Find(exit.name);
  if (c == nullptr) return nullptr;
  c->exit = exit;
  c->exited_during_mission = during_mission;
  return c;
}

const ChildRecord* FleetLauncher::PollExit(bool during_mission) {
  while (!pending_exits_.empty()) {
    const process::ChildExit exit = pending_exits_.front();
    pending_exits_.erase(pending_exits_.begin());
    if (const ChildRecord* c = Record(exit, during_mission)) return c;
  }
  while (std::optional<process::ChildExit> exit = group_.Poll()) {
    if (const ChildRecord* c = Record(*exit, during_mission)) return c;
  }
  return nullptr;
}

Status FleetLauncher::KillRobot(int robot) {
  if (robot < 0 || robot + 1 >= static_cast<int>(fleet_.size())) {
    return NotFoundError("no robot " + std::to_string(robot) + " to kill");
  }
  ChildRecord& c = fleet_[1 + robot];
  SampleCpu();
  c.killed_by_test = true;
  return group_.Kill(c.name, SIGKILL);
}

Status FleetLauncher::KillStation(bool as_crash) {
  if (!station_ || station_->exit) return NotFoundError("no running ground station to kill");
  SampleCpu();
  station_->killed_by_test = !as_crash;
  return group_.Kill(station_->name, SIGKILL);
}

Status FleetLauncher::KillSimulator() {
  if (fleet_.empty() || fleet_[0].exit) return NotFoundError("no running simulator to kill");
  SampleCpu();
  return group_.Kill(fleet_[0].name, SIGKILL);
}

Status FleetLauncher::RestartFleet(std::vector<Pose2> starts, Duration grace,
                                   const std::function<void()>& between) {
  CARTO_CHECK(starts.size() == options_.starts.size());
  std::vector<std::string> names;
  for (const ChildRecord& c : fleet_) {
    if (c.exit) continue;
    names.push_back(c.name);
    (void)group_.Kill(c.name, SIGTERM);
  }
  auto running = [&] {
    return std::any_of(names.begin(), names.end(),
                       [&](const std::string& n) { return group_.Contains(n); });
  };
  auto wait = [&](Duration d) {
    const auto deadline = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(d);
    while (running() && SteadyClock::now() < deadline) {
      std::optional<process::ChildExit> exit = group_.WaitAny(std::chrono::milliseconds(100));
      // Another child's exit (the station) is kept for PollExit.
      if (exit && std::find(names.begin(), names.end(), exit->name) == names.end()) {
        pending_exits_.push_back(*exit);
      }
    }
  };
  wait(grace);
  for (const std::string& n : names) {
    if (group_.Contains(n)) (void)group_.Kill(n, SIGKILL);
  }
  wait(std::chrono::seconds(5));
  if (running()) return InternalError("the simulator or a node outlived SIGKILL");
  // The idle nodes' files (journal, map, stats) belong to the old starts.
  for (size_t r = 0; r < starts.size(); ++r) {
    std::error_code ec;
    std::filesystem::remove_all(options_.out_dir + "/robot_" + std::to_string(r), ec);
  }
  fleet_.clear();
  options_.starts = std::move(starts);
  if (between) between();
  return StartFleet();
}

void FleetLauncher::StopAll(Duration grace) {
  SampleCpu();
  for (const process::ChildExit& exit : group_.StopAll(grace)) Record(exit, false);
}

void FleetLauncher::SampleCpu() {
  auto sample = [](ChildRecord& c) {
    if (c.exit) return;
    if (std::optional<double> cpu = ProcCpuSeconds(c.pid)) c.cpu_seconds = cpu;
    if (std::optional<double> rss = ProcPeakRssMib(c.pid)) c.peak_rss_mib = rss;
  };
  for (ChildRecord& c : fleet_) sample(c);
  if (station_) sample(*station_);
}

std::vector<const ChildRecord*> FleetLauncher::children() const {
  std::vector<const ChildRecord*> out;
  for (const ChildRecord& c : fleet_) out.push_back(&c);
  if (station_) out.push_back(&*station_);
  return out;
}

const ChildRecord& FleetLauncher::robot(int robot) const {
  CARTO_CHECK(robot >= 0 && robot + 1 < static_cast<int>(fleet_.size()));
  return fleet_[1 + robot];
}

}  // namespace cartomatic::mission_run
