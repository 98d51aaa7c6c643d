#include "robot/apps/mission_runner.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "gcs_server/http/http_client.h"
#include "robot/evaluation/coverage.h"
#include "robot/evaluation/map_accuracy.h"
#include "robot/evaluation/map_agreement.h"
#include "robot/mission/mission_monitor.h"
#include "robot/sim/world.h"
#include "shared/core/map_tiles.h"
#include "shared/dds/conversions.h"
#include "shared/dds/counters.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/io/file_util.h"
#include "shared/io/line_plot.h"
#include "shared/io/ros_map.h"
#include "shared/io/trajectory_file.h"
#include "shared/process/process_group.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::apps {
namespace {

using nlohmann::json;

// How much the robots' own maps disagree (issue 5 §3): every pair of the
// full-resolution maps the nodes wrote, compared in the mission frame
// (evaluation/map_agreement.h). A robot without a map is left out.
json MapAgreementJson(const std::string& dir) {
  std::vector<std::pair<int, Grid2D<uint8_t>>> maps;
  for (int r = 0;; ++r) {
    const std::string yaml = dir + "/robot_" + std::to_string(r) + "/map.yaml";
    if (!std::filesystem::exists(dir + "/robot_" + std::to_string(r))) break;
    Result<io::LoadedMap> map = io::LoadRosMap(yaml);
    if (map.ok()) maps.emplace_back(r, std::move(map->occupancy));
  }
  json pairs = json::array();
  double worst_conflict = 0.0;
  double worst_match = 1.0;
  for (size_t a = 0; a < maps.size(); ++a) {
    for (size_t b = a + 1; b < maps.size(); ++b) {
      const evaluation::MapAgreement m = evaluation::CompareMaps(maps[a].second, maps[b].second);
      if (m.both_known == 0) continue;
      pairs.push_back({{"robots", {maps[a].first, maps[b].first}},
                       {"cells_both_known", m.both_known},
                       {"conflict_fraction", m.conflict_fraction()},
                       {"wall_match", m.wall_match()}});
      worst_conflict = std::max(worst_conflict, m.conflict_fraction());
      worst_match = std::min(worst_match, m.wall_match());
    }
  }
  return {{"pairs", pairs},
          {"worst_conflict_fraction", worst_conflict},
          {"worst_wall_match", worst_match},
          {"note",
           "conflict: cells both maps know where one says wall and the other free; wall_match: "
           "share of the first map's walls with a wall of the other within 0.10 m"}};
}

using SteadyClock = std::chrono::steady_clock;

double WallSince(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

std::string RobotName(int robot) { return "robot_" + std::to_string(robot); }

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

std::string SignalText(int signal) {
  const char* abbrev = sigabbrev_np(signal);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal);
}

// The last lines of a child's log, to quote when it fails.
std::string LogTail(const std::string& path, int lines) {
  Result<std::string> text = io::ReadFileToString(path);
  if (!text.ok() || text->empty()) return "";
  std::string s = *text;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  size_t pos = s.size();
  for (int i = 0; i < lines && pos != std::string::npos && pos > 0; ++i) {
    pos = s.rfind('\n', pos - 1);
  }
  return pos == std::string::npos ? s : s.substr(pos + 1);
}

json OptionalSeconds(const std::optional<double>& s) { return s ? json(*s) : json(nullptr); }

// One child process and what happened to it.
struct ChildRecord {
  std::string name;
  int robot = -1;  // -1 for the simulator.
  pid_t pid = 0;
  std::string log_path;
  std::optional<double> cpu_seconds;  // Last /proc sample while it ran.
  std::optional<process::ChildExit> exit;
  bool exited_during_mission = false;  // Before the supervisor stopped everything.
  bool killed_by_test = false;         // --kill-robot-after.
};

// Bytes the mission received from one robot (estimated payload, TopicTraits::WireSize).
struct Received {
  std::map<std::string, dds::BytesCounter::Entry> topics;
  void Add(std::string_view topic, size_t bytes) {
    auto& e = topics[std::string(topic)];
    ++e.samples;
    e.bytes += bytes;
  }
};

class Mission {
 public:
  Mission(const sim_dds::LoadedScenario& world, const MissionRunOptions& options)
      : world_(world), options_(options) {}

  int Run();

 private:
  enum class Stage { kStartup, kRunning, kAborting, kOver };

  Status Prepare();
  Status WireDds();
  Status SpawnAll();
  void HandleExit(const process::ChildExit& exit, bool during_mission);
  Status PublishCommand(MissionCommandKind kind);
  Status SpawnGcs();
  Result<gcs::HttpClientReply> GcsCall(const std::string& method, const std::string& target,
                                       const std::string& body = {});
  void OnObservedCommand(const MissionCommand& c);
  void FollowStartup();
  Status DownloadBundle();
  bool ReadyToStart() const;
  void StartMission();
  void BeginAbort(const std::string& why);
  void Finish(const std::string& outcome);
  void SampleCpu();
  void PrintProgress();
  Status WriteOutputs();
  json RobotSummary(int robot) const;
  json Summary() const;
  int ExitCode() const;

  const sim_dds::LoadedScenario& world_;
  MissionRunOptions options_;
  int robots_ = 0;

  std::unique_ptr<mission::MissionMonitor> monitor_;
  process::ProcessGroup group_;
  std::vector<ChildRecord> children_;  // [0] = sim, [1 + r] = robot r.
  std::vector<Received> received_;
  dds::DropCounter drops_;

  Stage stage_ = Stage::kStartup;
  std::string outcome_ = "not started";
  std::string failure_;  // Why the mission failed (exit code 1), empty if it did not.
  std::optional<Time> clock_;
  SteadyClock::time_point wall_start_;
  std::optional<SteadyClock::time_point> wall_mission_start_;
  std::optional<SteadyClock::time_point> wall_abort_;
  double mission_wall_s_ = 0.0;
  Time next_progress_{};
  SteadyClock::time_point next_wait_note_;
  int interrupted_by_ = 0;
  bool kill_done_ = false;
  uint32_t mission_id_ = 1;
  double reachable_m2_ = 0.0;

  // Declaration order = destruction in reverse: the loop and entities before
  // the participant.
  std::optional<dds::Participant> participant_;
  std::optional<dds::Topic<cartomatic_msgs_SimClock>> clock_topic_;
  std::optional<dds::Topic<cartomatic_msgs_RobotState>> state_topic_;
  std::optional<dds::Topic<cartomatic_msgs_MapTile>> tile_topic_;
  std::optional<dds::Topic<cartomatic_msgs_GroundTruthPose>> truth_topic_;
  std::optional<dds::Topic<cartomatic_msgs_MissionCommand>> mission_topic_;
  std::optional<dds::Reader<cartomatic_msgs_SimClock>> clock_reader_;
  std::optional<dds::Reader<cartomatic_msgs_RobotState>> state_reader_;
  std::optional<dds::Reader<cartomatic_msgs_MapTile>> tile_reader_;
  std::optional<dds::Reader<cartomatic_msgs_GroundTruthPose>> truth_reader_;
  std::optional<dds::Writer<cartomatic_msgs_MissionCommand>> mission_writer_;
  std::optional<dds::Reader<cartomatic_msgs_MissionCommand>> mission_reader_;
  std::unique_ptr<dds::DdsLoop> loop_;

  // Ground station (options_.gcs).
  std::optional<ChildRecord> gcs_child_;
  uint16_t gcs_port_ = 0;
  std::string gcs_token_;
  bool start_requested_ = false;
  std::optional<SteadyClock::time_point> first_start_try_;
  SteadyClock::time_point next_start_try_{};
  bool operator_prompted_ = false;
  struct ObservedStart {
    uint32_t mission_id = 0;
    std::vector<int> robots;  // Empty = every robot.
    SteadyClock::time_point first_seen;
  };
  std::optional<ObservedStart> observed_start_;
  bool observed_abort_ = false;
  std::string gcs_bundle_;  // Downloaded archive, empty if none.
};

Status Mission::Prepare() {
  robots_ = world_.scenario.robots;
  std::error_code ec;
  for (const std::string& dir :
       {options_.out_dir, options_.out_dir + "/logs", options_.out_dir + "/trajectories"}) {
    std::filesystem::create_directories(dir, ec);
    if (ec) return UnavailableError("cannot create " + dir + ": " + ec.message());
  }
  // The simulator gets the resolved scenario: every start explicit, the map
  // path absolute (scenario.json lives in the output folder).
  sim::Scenario resolved = world_.scenario;
  resolved.starts = world_.starts;
  resolved.start_near.reset();
  if (!resolved.map_path.empty()) {
    resolved.map_path =
        std::filesystem::absolute(resolved.map_path, ec).lexically_normal().string();
  }
  CARTO_RETURN_IF_ERROR(sim_dds::WriteScenarioFile(options_.out_dir + "/scenario.json", resolved));

  // Coverage counts against what a robot's footprint can reach from the starts.
  std::vector<CellIndex> start_cells;
  for (const Pose2& p : world_.starts) {
    start_cells.push_back(world_.occupancy.limits().WorldToCell(p.translation()));
  }
  Grid2D<uint8_t> reachable =
      evaluation::ReachableArea(world_.occupancy, start_cells, options_.robot_radius);
  const double cell_area = std::pow(reachable.limits().resolution(), 2);
  reachable_m2_ = cell_area * static_cast<double>(std::count_if(reachable.data().begin(),
                                                                reachable.data().end(),
                                                                [](uint8_t v) { return v != 0; }));
  mission::MissionMonitorOptions m;
  m.robots = robots_;
  m.coverage_period = options_.coverage_period;
  m.time_limit = world_.scenario.time_limit;
  monitor_ = std::make_unique<mission::MissionMonitor>(std::move(reachable), m);
  received_.resize(robots_);
  return Status::Ok();
}

Status Mission::WireDds() {
  Result<dds::Participant> participant = dds::Participant::Create(options_.domain);
  if (!participant.ok()) return participant.status();
  participant_.emplace(std::move(participant).value());
  auto topic = [&](auto& slot, auto tag) -> Status {
    using T = decltype(tag);
    Result<dds::Topic<T>> t = dds::Topic<T>::Create(*participant_);
    if (!t.ok()) return t.status();
    slot.emplace(std::move(t).value());
    return Status::Ok();
  };
  CARTO_RETURN_IF_ERROR(topic(clock_topic_, cartomatic_msgs_SimClock{}));
  CARTO_RETURN_IF_ERROR(topic(state_topic_, cartomatic_msgs_RobotState{}));
  CARTO_RETURN_IF_ERROR(topic(tile_topic_, cartomatic_msgs_MapTile{}));
  CARTO_RETURN_IF_ERROR(topic(truth_topic_, cartomatic_msgs_GroundTruthPose{}));
  CARTO_RETURN_IF_ERROR(topic(mission_topic_, cartomatic_msgs_MissionCommand{}));
  auto reader = [&](auto& slot, const auto& t) -> Status {
    auto r = std::remove_reference_t<decltype(*slot)>::Create(*participant_, *t);
    if (!r.ok()) return r.status();
    slot.emplace(std::move(r).value());
    return Status::Ok();
  };
  CARTO_RETURN_IF_ERROR(reader(clock_reader_, clock_topic_));
  CARTO_RETURN_IF_ERROR(reader(state_reader_, state_topic_));
  CARTO_RETURN_IF_ERROR(reader(tile_reader_, tile_topic_));
  CARTO_RETURN_IF_ERROR(reader(truth_reader_, truth_topic_));
  Result<dds::Writer<cartomatic_msgs_MissionCommand>> writer =
      dds::Writer<cartomatic_msgs_MissionCommand>::Create(*participant_, *mission_topic_);
  if (!writer.ok()) return writer.status();
  mission_writer_.emplace(std::move(writer).value());
  CARTO_RETURN_IF_ERROR(reader(mission_reader_, mission_topic_));

  dds::DdsLoopOptions loop_options;
  loop_options.limits.max_robots = robots_;
  Result<std::unique_ptr<dds::DdsLoop>> loop =
      dds::DdsLoop::Create(*participant_, &drops_, loop_options);
  if (!loop.ok()) return loop.status();
  loop_ = std::move(loop).value();
  const dds::MessageLimits limits = loop_options.limits;

  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&*mission_reader_, [this](MissionCommand c) { OnObservedCommand(c); }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(&*clock_reader_, [this](dds::SimClockState c) {
    if (!clock_ || c.stamp > *clock_) clock_ = c.stamp;
    monitor_->OnClock(c.stamp);
  }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(&*truth_reader_, [this](dds::RobotSample<dds::StampedPose>
                                                                     s) {
    if (Status st = monitor_->OnGroundTruth(s.robot_id, {s.data.stamp, s.data.pose}); !st.ok()) {
      drops_.Count("GroundTruthPose", st);
    }
  }));
  // RobotState and MapTile raw: the mission also counts what each robot sends.
  CARTO_RETURN_IF_ERROR(loop_->SubscribeRaw<cartomatic_msgs_RobotState>(
      &*state_reader_,
      [this, limits](const cartomatic_msgs_RobotState& m, const dds::SampleInfo& info) {
        using Traits = dds::TopicTraits<cartomatic_msgs_RobotState>;
        const bool known = m.robot_id >= 0 && m.robot_id < robots_;
        if (info.valid_data) {
          Result<RobotStatus> s = dds::FromMessage(m, limits);
          if (!s.ok()) {
            drops_.Count(Traits::kName, s.status());
          } else {
            received_[s->robot].Add(Traits::kName, Traits::WireSize(m));
            mission::RobotReport report;
            report.robot = s->robot;
            report.stamp = s->stamp;
            report.pose = s->pose;
            report.mode = s->mode;
            report.distance = s->distance;
            report.detail = s->detail;
            if (Status st = monitor_->OnRobotReport(report); !st.ok()) {
              drops_.Count(Traits::kName, st);
            }
          }
        }
        if (known && info.instance_state != dds::InstanceState::kAlive && stage_ != Stage::kOver) {
          monitor_->OnRobotLost(m.robot_id, info.instance_state == dds::InstanceState::kDisposed
                                                ? "RobotState disposed (node stopped)"
                                                : "RobotState has no writer (node gone)");
        }
      }));
  CARTO_RETURN_IF_ERROR(loop_->SubscribeRaw<cartomatic_msgs_MapTile>(
      &*tile_reader_,
      [this, limits](const cartomatic_msgs_MapTile& m, const dds::SampleInfo& info) {
        using Traits = dds::TopicTraits<cartomatic_msgs_MapTile>;
        if (!info.valid_data) return;
        Result<dds::RobotSample<MapTile>> t = dds::FromMessage(m, limits);
        if (!t.ok()) {
          drops_.Count(Traits::kName, t.status());
          return;
        }
        received_[t->robot_id].Add(Traits::kName, Traits::WireSize(m));
        if (Status st = monitor_->OnMapTile(t->robot_id, t->data); !st.ok()) {
          drops_.Count(Traits::kName, st);
        }
      }));
  return Status::Ok();
}

Status Mission::SpawnAll() {
  const std::string domain = std::to_string(options_.domain);
  const std::vector<std::pair<std::string, std::string>> env = {{"CARTOMATIC_DDS_DOMAIN", domain}};
  if (options_.gcs) CARTO_RETURN_IF_ERROR(SpawnGcs());
  const double duration =
      ToSeconds(world_.scenario.time_limit) + 300.0;  // The mission decides when to stop.
  ChildRecord sim;
  sim.name = "sim";
  sim.log_path = options_.out_dir + "/logs/sim.log";
  char lockstep[32];
  std::snprintf(lockstep, sizeof(lockstep), "%g", options_.lockstep_timeout_s);
  Result<pid_t> pid =
      group_.Spawn({.name = sim.name,
                    .argv = {options_.bin_dir + "/cartomatic-sim", "run", "--scenario",
                             options_.out_dir + "/scenario.json", "--domain", domain, "--stats",
                             options_.out_dir + "/sim_stats.json", "--duration",
                             std::to_string(duration), "--lockstep-timeout", lockstep},
                    .env = env,
                    .log_path = sim.log_path});
  if (!pid.ok()) return pid.status();
  sim.pid = *pid;
  children_.push_back(sim);

  for (int r = 0; r < robots_; ++r) {
    ChildRecord node;
    node.name = RobotName(r);
    node.robot = r;
    node.log_path = options_.out_dir + "/logs/" + node.name + ".log";
    const Pose2& s = world_.starts[r];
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
                                     std::to_string(robots_),
                                     "--out",
                                     options_.out_dir};
    if (!options_.node_config.empty()) {
      argv.push_back("--config");
      argv.push_back(options_.node_config);
    }
    Result<pid_t> p =
        group_.Spawn({.name = node.name, .argv = argv, .env = env, .log_path = node.log_path});
    if (!p.ok()) return p.status();
    node.pid = *p;
    children_.push_back(node);
  }
  // After the robots: children_[1 + r] stays robot r.
  if (gcs_child_) children_.push_back(*gcs_child_);
  return Status::Ok();
}

// A free TCP port on the loopback (the kernel's choice; released at once, so
// another process could take it first — the server then fails to bind, loudly).
static uint16_t FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  uint16_t port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

Status Mission::SpawnGcs() {
  gcs_port_ = options_.gcs_port != 0 ? options_.gcs_port : FreeLoopbackPort();
  if (gcs_port_ == 0) return UnavailableError("no free TCP port for the ground station");
  const std::string data_dir = options_.out_dir + "/gcs";
  ChildRecord gcs;
  gcs.name = "gcs";
  gcs.robot = -2;
  gcs.log_path = options_.out_dir + "/logs/gcs.log";
  char area[32];
  std::snprintf(area, sizeof(area), "%.3f", reachable_m2_);
  Result<pid_t> pid =
      group_.Spawn({.name = gcs.name,
                    .argv = {options_.bin_dir + "/gcs-server", "--data-dir", data_dir, "--bind",
                             options_.gcs_bind, "--port", std::to_string(gcs_port_), "--domain",
                             std::to_string(options_.domain), "--reference-area", area},
                    .log_path = gcs.log_path});
  if (!pid.ok()) return pid.status();
  gcs.pid = *pid;
  gcs_child_ = gcs;
  // The token file appears at the server's first start; health answers once it listens.
  const auto deadline = SteadyClock::now() + std::chrono::seconds(30);
  while (SteadyClock::now() < deadline) {
    if (gcs_token_.empty()) {
      Result<std::string> token = io::ReadFileToString(data_dir + "/token");
      if (token.ok()) {
        gcs_token_ = *token;
        while (!gcs_token_.empty() && std::isspace(static_cast<unsigned char>(gcs_token_.back()))) {
          gcs_token_.pop_back();
        }
      }
    }
    if (!gcs_token_.empty()) {
      Result<gcs::HttpClientReply> health = GcsCall("GET", "/api/v1/health");
      if (health.ok() && health->status == 200) {
        std::fprintf(stderr, "mission: ground station at http://%s:%u/ (data in %s)\n",
                     options_.gcs_bind.c_str(), gcs_port_, data_dir.c_str());
        return Status::Ok();
      }
    }
    if (std::optional<process::ChildExit> exit = group_.Poll()) {
      return UnavailableError("gcs-server exited at startup (" + exit->ToString() + "); see " +
                              gcs.log_path + ":\n" + LogTail(gcs.log_path, 5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return UnavailableError("gcs-server did not answer within 30 s; see " + gcs.log_path);
}

Result<gcs::HttpClientReply> Mission::GcsCall(const std::string& method, const std::string& target,
                                              const std::string& body) {
  gcs::HttpClientRequest request;
  request.method = method;
  request.target = target;
  request.body = body;
  request.headers.push_back({"Authorization", "Bearer " + gcs_token_});
  return gcs::HttpFetch(options_.gcs_bind, gcs_port_, request, std::chrono::seconds(10));
}

// The MissionCommands on the bus (ours, the ground station's or anyone's).
void Mission::OnObservedCommand(const MissionCommand& c) {
  if (!options_.gcs) return;
  if (c.kind == MissionCommandKind::kStart) {
    if (observed_start_ && c.mission_id < observed_start_->mission_id) return;  // History.
    if (!observed_start_ || c.mission_id != observed_start_->mission_id) {
      observed_start_ = ObservedStart{c.mission_id, {}, SteadyClock::now()};
    }
    if (c.robot != kAllRobots) observed_start_->robots.push_back(c.robot);
  } else if (c.kind == MissionCommandKind::kAbort && observed_start_ &&
             c.mission_id == observed_start_->mission_id) {
    observed_abort_ = true;
  }
}

// Startup with a ground station: ask it to start (or wait for the operator),
// then follow the start it publishes.
void Mission::FollowStartup() {
  if (observed_start_) {
    // Addressed starts come one per robot: give the last ones a moment.
    if (!observed_start_->robots.empty() &&
        SteadyClock::now() - observed_start_->first_seen < std::chrono::milliseconds(500)) {
      return;
    }
    mission_id_ = observed_start_->mission_id;
    if (!observed_start_->robots.empty()) {
      for (int r = 0; r < robots_; ++r) {
        const auto& in = observed_start_->robots;
        if (std::find(in.begin(), in.end(), r) == in.end()) {
          monitor_->OnRobotLost(r, "not in the mission");
        }
      }
    }
    monitor_->Start(*clock_);
    wall_mission_start_ = SteadyClock::now();
    next_progress_ = *clock_ + options_.progress_period;
    stage_ = Stage::kRunning;
    std::fprintf(stderr, "mission: mission %u started through the ground station at t = %.1f s\n",
                 mission_id_, ToSeconds(*clock_));
    return;
  }
  if (options_.operator_start) {
    if (!operator_prompted_) {
      operator_prompted_ = true;
      std::fprintf(stderr,
                   "\n  Dashboard: http://%s:%u/\n  Operator token: %s\n  The robots are "
                   "ready: log in and start the mission from the dashboard (Ctrl-C to quit).\n\n",
                   options_.gcs_bind.c_str(), gcs_port_, gcs_token_.c_str());
    }
    return;
  }
  if (start_requested_ || SteadyClock::now() < next_start_try_) return;
  json body{{"robots", robots_}, {"time_limit_s", ToSeconds(world_.scenario.time_limit)}};
  if (!world_.scenario.strategy.empty()) body["strategy"] = world_.scenario.strategy;
  Result<gcs::HttpClientReply> reply = GcsCall("POST", "/api/v1/missions", body.dump());
  if (reply.ok() && reply->status == 201) {
    start_requested_ = true;
    return;
  }
  // The station may not have heard from every robot yet (503): try again for a while.
  if (!first_start_try_) first_start_try_ = SteadyClock::now();
  const bool retry = reply.ok() && reply->status == 503 &&
                     SteadyClock::now() - *first_start_try_ < std::chrono::seconds(30);
  if (retry) {
    next_start_try_ = SteadyClock::now() + std::chrono::milliseconds(500);
    return;
  }
  failure_ =
      "the ground station refused the start: " +
      (reply.ok() ? std::to_string(reply->status) + " " + reply->body : reply.status().ToString());
  Finish("failed");
}

Status Mission::DownloadBundle() {
  Result<gcs::HttpClientReply> reply =
      GcsCall("GET", "/api/v1/missions/" + std::to_string(mission_id_) + "/bundle.zip");
  if (!reply.ok()) return reply.status();
  if (reply->status != 200) {
    return UnavailableError("bundle.zip: HTTP " + std::to_string(reply->status) + " " +
                            reply->body);
  }
  gcs_bundle_ = options_.out_dir + "/gcs_bundle.zip";
  return io::WriteFileAtomically(gcs_bundle_, reply->body);
}

void Mission::HandleExit(const process::ChildExit& exit, bool during_mission) {
  auto it = std::find_if(children_.begin(), children_.end(),
                         [&](const ChildRecord& c) { return c.name == exit.name; });
  if (it == children_.end()) return;
  it->exit = exit;
  it->exited_during_mission = during_mission;
  if (!during_mission) return;
  if (it->name == "gcs") {
    std::fprintf(stderr, "mission: the ground station stopped: %s; see %s\n",
                 exit.ToString().c_str(), it->log_path.c_str());
    failure_ = "the ground station stopped: " + exit.ToString();
    Finish("gcs_crashed");
    return;
  }
  if (it->robot < 0) {
    // The world is gone: nothing can continue.
    const std::string tail = LogTail(it->log_path, 5);
    std::fprintf(stderr, "mission: the simulator stopped: %s; see %s%s%s\n",
                 exit.ToString().c_str(), it->log_path.c_str(), tail.empty() ? "" : "\n",
                 tail.c_str());
    if (!exit.clean()) failure_ = "the simulator crashed: " + exit.ToString();
    Finish(exit.clean() ? "sim_ended" : "sim_crashed");
    return;
  }
  std::fprintf(stderr, "mission: %s%s; the other robots carry on\n", exit.ToString().c_str(),
               it->killed_by_test ? " (--kill-robot-after)" : "");
  if (!it->killed_by_test) {
    const std::string tail = LogTail(it->log_path, 3);
    if (!tail.empty()) std::fprintf(stderr, "  %s:\n%s\n", it->log_path.c_str(), tail.c_str());
  }
  monitor_->OnRobotLost(it->robot, exit.ToString());
}

Status Mission::PublishCommand(MissionCommandKind kind) {
  MissionCommand c;
  c.mission_id = mission_id_;
  c.kind = kind;
  c.robot = kAllRobots;
  if (world_.scenario.time_limit > Duration::zero()) c.time_limit = world_.scenario.time_limit;
  if (!world_.scenario.strategy.empty()) c.strategy = world_.scenario.strategy;
  c.stamp = clock_.value_or(Time());
  return mission_writer_->Write(dds::ToMessage(c));
}

bool Mission::ReadyToStart() const {
  if (!clock_) return false;
  int up = 0;
  for (int r = 0; r < robots_; ++r) {
    const mission::RobotRecord& rec = monitor_->robot(r);
    if (rec.lost) continue;
    if (!rec.seen || rec.mode != RobotMode::kIdle) return false;
    ++up;
  }
  return up > 0;
}

void Mission::StartMission() {
  if (Status s = PublishCommand(MissionCommandKind::kStart); !s.ok()) {
    failure_ = "cannot publish the start command: " + s.ToString();
    Finish("failed");
    return;
  }
  monitor_->Start(*clock_);
  wall_mission_start_ = SteadyClock::now();
  next_progress_ = *clock_ + options_.progress_period;
  stage_ = Stage::kRunning;
  std::fprintf(stderr, "mission: started at t = %.1f s (simulated), %d robots, strategy %s\n",
               ToSeconds(*clock_), robots_, world_.scenario.strategy.c_str());
}

void Mission::BeginAbort(const std::string& why) {
  bool sent = false;
  if (options_.gcs && !observed_abort_) {
    Result<gcs::HttpClientReply> reply =
        GcsCall("POST", "/api/v1/missions/" + std::to_string(mission_id_) + "/abort");
    sent = reply.ok() && reply->status == 200;
    if (!sent) {
      std::fprintf(
          stderr, "mission: the ground station did not take the abort (%s): publishing it\n",
          reply.ok() ? std::to_string(reply->status).c_str() : reply.status().ToString().c_str());
    }
  }
  if (!sent && !observed_abort_) {
    if (Status s = PublishCommand(MissionCommandKind::kAbort); !s.ok()) {
      std::fprintf(stderr, "mission: cannot publish the abort: %s\n", s.ToString().c_str());
    }
  }
  monitor_->MarkAborted(monitor_->now());
  wall_abort_ = SteadyClock::now();
  outcome_ = why;
  stage_ = Stage::kAborting;
  std::fprintf(stderr, "mission: abort (%s) at %.1f s of the mission\n", why.c_str(),
               monitor_->elapsed_s());
}

void Mission::Finish(const std::string& outcome) {
  if (stage_ == Stage::kOver) return;
  outcome_ = outcome;
  stage_ = Stage::kOver;
}

void Mission::SampleCpu() {
  for (ChildRecord& c : children_) {
    if (c.exit) continue;
    if (std::optional<double> cpu = ProcCpuSeconds(c.pid)) c.cpu_seconds = cpu;
  }
}

void Mission::PrintProgress() {
  std::string states;
  for (int r = 0; r < robots_; ++r) {
    const mission::RobotRecord& rec = monitor_->robot(r);
    if (!states.empty()) states += ' ';
    states += rec.lost ? "lost" : std::string(RobotModeName(rec.mode));
  }
  const double wall = wall_mission_start_ ? WallSince(*wall_mission_start_) : 0.0;
  std::fprintf(stderr, "mission: %6.0f s  coverage %5.1f %%  [%s]  x%.2f real time\n",
               monitor_->elapsed_s(), 100.0 * monitor_->last_coverage(), states.c_str(),
               wall > 0 ? monitor_->elapsed_s() / wall : 0.0);
}

int Mission::Run() {
  process::ShutdownSignal shutdown;  // Early, so that an early Ctrl-C is not lost.
  wall_start_ = SteadyClock::now();
  if (Status s = Prepare(); !s.ok()) {
    std::fprintf(stderr, "mission: error: %s\n", s.ToString().c_str());
    return kMissionFailed;
  }
  if (Status s = WireDds(); !s.ok()) {
    std::fprintf(stderr, "mission: error: DDS: %s\n", s.ToString().c_str());
    return kMissionFailed;
  }
  std::fprintf(stderr, "mission: %d robots in %s, DDS domain %u, %s, outputs in %s\n", robots_,
               world_.source.c_str(), options_.domain,
               world_.scenario.speed > 0 ? ("x" + std::to_string(world_.scenario.speed)).c_str()
                                         : "lockstep",
               options_.out_dir.c_str());
  if (Status s = SpawnAll(); !s.ok()) {
    std::fprintf(stderr, "mission: error: %s\n", s.ToString().c_str());
    group_.StopAll(FromSeconds(options_.stop_grace_s));
    return kMissionFailed;
  }
  next_wait_note_ = SteadyClock::now() + std::chrono::seconds(10);

  while (stage_ != Stage::kOver) {
    Result<int> handled = loop_->RunOnce(std::chrono::milliseconds(20));
    if (!handled.ok()) {
      failure_ = "DDS: " + handled.status().ToString();
      Finish("failed");
      break;
    }
    while (std::optional<process::ChildExit> exit = group_.Poll()) HandleExit(*exit, true);
    if (stage_ == Stage::kOver) break;

    if (shutdown.requested() && interrupted_by_ == 0) {
      interrupted_by_ = shutdown.signal_number() > 0 ? shutdown.signal_number() : SIGTERM;
      std::fprintf(stderr, "mission: %s: stopping\n", SignalText(interrupted_by_).c_str());
      if (stage_ == Stage::kRunning) {
        BeginAbort("interrupted");
      } else if (stage_ == Stage::kStartup) {
        Finish("interrupted");
        break;
      }
    }

    switch (stage_) {
      case Stage::kStartup:
        if (options_.gcs && clock_ && (observed_start_ || ReadyToStart())) {
          FollowStartup();
        } else if (ReadyToStart()) {
          StartMission();
        } else if (WallSince(wall_start_) > options_.startup_timeout_s) {
          std::string missing;
          for (int r = 0; r < robots_; ++r) {
            const mission::RobotRecord& rec = monitor_->robot(r);
            if (!rec.lost && (!rec.seen || rec.mode != RobotMode::kIdle)) {
              missing += " " + RobotName(r) + (rec.seen ? " (not idle)" : " (silent)");
            }
          }
          if (!clock_) missing += " sim (no SimClock)";
          if (options_.keep_going && clock_) {
            std::fprintf(stderr, "mission: starting without%s\n", missing.c_str());
            for (int r = 0; r < robots_; ++r) {
              if (!monitor_->robot(r).seen) monitor_->OnRobotLost(r, "never reported");
            }
            if (ReadyToStart()) StartMission();
          }
          if (stage_ == Stage::kStartup) {
            failure_ = "startup: no start after " + std::to_string(options_.startup_timeout_s) +
                       " s (wall), waiting for" + missing + "; see " + options_.out_dir + "/logs";
            Finish("startup_failed");
          }
        } else if (SteadyClock::now() >= next_wait_note_) {
          std::fprintf(stderr, "mission: waiting for the processes: %d of %d robots reported%s\n",
                       monitor_->robots_seen(), robots_, clock_ ? "" : ", no SimClock yet");
          next_wait_note_ += std::chrono::seconds(10);
        }
        break;
      case Stage::kRunning: {
        const double elapsed = monitor_->elapsed_s();
        if (options_.kill_robot_after && !kill_done_ &&
            elapsed >= options_.kill_robot_after->second) {
          kill_done_ = true;
          const int r = options_.kill_robot_after->first;
          ChildRecord& c = children_[1 + r];
          SampleCpu();
          c.killed_by_test = true;
          std::fprintf(stderr, "mission: --kill-robot-after: SIGKILL to %s at %.1f s\n",
                       c.name.c_str(), elapsed);
          if (Status s = group_.Kill(c.name, SIGKILL); !s.ok()) {
            std::fprintf(stderr, "mission: %s\n", s.ToString().c_str());
          }
        }
        if (observed_abort_) {
          std::fprintf(stderr, "mission: aborted from the ground station\n");
          BeginAbort("aborted");
        } else if (options_.abort_after_s && elapsed >= *options_.abort_after_s) {
          BeginAbort("aborted");
        } else if (std::optional<MissionEnd> done = monitor_->Done()) {
          Finish(std::string(MissionEndName(*done)));
        }
        break;
      }
      case Stage::kAborting: {
        const bool settled =
            monitor_->AllFinished() &&
            monitor_->now() >= *monitor_->abort_time() + FromSeconds(options_.abort_settle_s);
        if (settled) {
          Finish(outcome_);
        } else if (WallSince(*wall_abort_) > options_.abort_wall_timeout_s) {
          std::fprintf(stderr, "mission: the robots did not all stop within %.0f s (wall)\n",
                       options_.abort_wall_timeout_s);
          Finish(outcome_);
        }
        break;
      }
      case Stage::kOver:
        break;
    }
    if (stage_ != Stage::kStartup && monitor_->started() && monitor_->now() >= next_progress_) {
      PrintProgress();
      SampleCpu();
      next_progress_ += options_.progress_period;
    }
  }
  if (wall_mission_start_) mission_wall_s_ = WallSince(*wall_mission_start_);
  PrintProgress();

  if (options_.gcs && monitor_->started() && gcs_child_) {
    // Give the station a moment to close its mission record, then fetch the
    // archive an operator would download (a real check that downloads work).
    const auto deadline = SteadyClock::now() + std::chrono::seconds(10);
    while (SteadyClock::now() < deadline) {
      Result<gcs::HttpClientReply> m =
          GcsCall("GET", "/api/v1/missions/" + std::to_string(mission_id_));
      if (m.ok() && m->status == 200 && m->body.find("\"state\":\"running\"") == std::string::npos)
        break;
      // The DDS loop stays idle: the mission is over, its clock must not move on.
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (Status s = DownloadBundle(); !s.ok()) {
      std::fprintf(stderr, "mission: downloading the ground station's bundle: %s\n",
                   s.ToString().c_str());
      if (failure_.empty()) failure_ = "ground station download: " + s.ToString();
    } else {
      std::fprintf(stderr, "mission: ground station archive: %s\n", gcs_bundle_.c_str());
    }
  }
  if (options_.stay_after && options_.gcs && interrupted_by_ == 0 && !shutdown.requested()) {
    std::fprintf(stderr,
                 "mission: %s. The dashboard stays up at http://%s:%u/ for downloads; Ctrl-C to "
                 "stop everything.\n",
                 outcome_.c_str(), options_.gcs_bind.c_str(), gcs_port_);
    // The DDS loop stays idle meanwhile, so that the mission's figures (its
    // clock, coverage) are those of its end, not of the wait.
    while (!shutdown.WaitFor(std::chrono::seconds(60))) {
    }
  }

  // Stop everything: SIGTERM (the nodes write their files), then SIGKILL.
  SampleCpu();
  std::fprintf(stderr, "mission: %s; stopping the processes\n", outcome_.c_str());
  for (const process::ChildExit& exit : group_.StopAll(FromSeconds(options_.stop_grace_s))) {
    HandleExit(exit, false);
  }
  monitor_->Finish();
  if (monitor_->started()) {
    if (Status s = WriteOutputs(); !s.ok()) {
      std::fprintf(stderr, "mission: error writing the outputs: %s\n", s.ToString().c_str());
      if (failure_.empty()) failure_ = "outputs: " + s.ToString();
    }
  } else {
    // Not started: still leave what happened.
    json summary = Summary();
    (void)io::WriteFileAtomically(options_.out_dir + "/summary.json", summary.dump(2) + "\n");
  }
  if (!failure_.empty()) std::fprintf(stderr, "mission: error: %s\n", failure_.c_str());
  return ExitCode();
}

int Mission::ExitCode() const {
  if (!failure_.empty()) return kMissionFailed;
  if (interrupted_by_ != 0) return 128 + interrupted_by_;
  if (!options_.keep_going) {
    for (const ChildRecord& c : children_) {
      if (c.robot >= 0 && c.exit && !c.exit->clean() && !c.killed_by_test) {
        return kMissionRobotCrashed;
      }
    }
  }
  return kMissionOk;
}

json ReadJsonFile(const std::string& path) {
  Result<std::string> text = io::ReadFileToString(path);
  if (!text.ok()) return nullptr;
  json j = json::parse(*text, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? json(nullptr) : j;
}

// Robot-to-robot topics (the 20 kB/s budget, docs/protocol.md "Bandwidth").
bool IsFleetTopic(std::string_view topic) {
  return topic == dds::TopicTraits<cartomatic_msgs_RobotState>::kName ||
         topic == dds::TopicTraits<cartomatic_msgs_MapTile>::kName;
}

json Mission::RobotSummary(int robot) const {
  const mission::RobotRecord& rec = monitor_->robot(robot);
  const ChildRecord& child = children_[1 + robot];
  const mission::TrajectoryError error = monitor_->TrajectoryErrorOf(robot);
  json out = {
      {"robot", robot},
      {"final_state", rec.lost ? "lost" : std::string(RobotModeName(rec.mode))},
      {"last_reported_state", std::string(RobotModeName(rec.mode))},
      {"detail", rec.detail},
      {"lost", rec.lost},
      {"lost_reason", rec.lost_reason},
      {"distance_m", rec.distance_estimated},
      {"distance_truth_m", rec.distance_truth},
      {"trajectory_pairs", error.pairs},
      {"trajectory_rmse_m", error.pairs ? json(error.rmse) : json(nullptr)},
      {"trajectory_max_error_m", error.pairs ? json(error.max) : json(nullptr)},
      {"finished_after_s", rec.final_at && monitor_->start_time()
                               ? json(ToSeconds(*rec.final_at - *monitor_->start_time()))
                               : json(nullptr)},
  };
  // DDS bytes: the node's own count (stats.json, over its simulated and wall
  // lifetime); what the mission received from it otherwise (a node killed
  // before writing its stats).
  const json stats = ReadJsonFile(options_.out_dir + "/" + RobotName(robot) + "/stats.json");
  json dds_out;
  if (stats.is_object() && stats.contains("dds_bytes_written")) {
    const double sim_s = stats.value("simulated_seconds", 0.0);
    const double wall_s = stats.value("wall_seconds", 0.0);
    uint64_t fleet = 0, all = 0;
    json topics = json::object();
    for (const auto& [topic, entry] : stats["dds_bytes_written"].items()) {
      const uint64_t bytes =
          entry.is_object() ? entry.value("bytes", uint64_t{0}) : entry.get<uint64_t>();
      all += bytes;
      if (IsFleetTopic(topic)) fleet += bytes;
      topics[topic] = {{"bytes", bytes}, {"bytes_per_sim_s", sim_s > 0 ? bytes / sim_s : 0.0}};
    }
    dds_out = {{"source", "node stats.json"},
               {"simulated_seconds", sim_s},
               {"wall_seconds", wall_s},
               {"fleet_bytes_per_sim_s", sim_s > 0 ? fleet / sim_s : 0.0},
               {"fleet_bytes_per_wall_s", wall_s > 0 ? fleet / wall_s : 0.0},
               {"all_bytes_per_sim_s", sim_s > 0 ? all / sim_s : 0.0},
               {"all_bytes_per_wall_s", wall_s > 0 ? all / wall_s : 0.0},
               {"topics", topics}};
    if (stats.contains("cpu_seconds")) out["cpu_seconds"] = stats["cpu_seconds"];
  } else {
    const double sim_s = monitor_->elapsed_s();
    uint64_t fleet = 0;
    json topics = json::object();
    for (const auto& [topic, entry] : received_[robot].topics) {
      fleet += entry.bytes;
      topics[topic] = {{"bytes", entry.bytes}, {"samples", entry.samples}};
    }
    dds_out = {{"source", "received by the mission (no stats.json)"},
               {"simulated_seconds", sim_s},
               {"fleet_bytes_per_sim_s", sim_s > 0 ? fleet / sim_s : 0.0},
               {"fleet_bytes_per_wall_s", mission_wall_s_ > 0 ? fleet / mission_wall_s_ : 0.0},
               {"topics", topics}};
    if (child.cpu_seconds) out["cpu_seconds"] = *child.cpu_seconds;
  }
  out["dds"] = dds_out;
  if (monitor_->abort_time()) {
    const Time abort = *monitor_->abort_time();
    out["abort"] = {
        {"aborted_after_s",
         rec.aborted_at ? json(ToSeconds(*rec.aborted_at - abort)) : json(nullptr)},
        {"moved_after_abort_m", monitor_->MovementAfter(robot, abort)},
        {"moved_after_1s_m", monitor_->MovementAfter(robot, abort + std::chrono::seconds(1))},
    };
  }
  return out;
}

json Mission::Summary() const {
  json robots = json::array();
  double fleet_rate_sum = 0.0, fleet_rate_max = 0.0;
  int fleet_rates = 0;
  if (monitor_) {
    for (int r = 0; r < robots_; ++r) {
      json rs = RobotSummary(r);
      const double rate = rs["dds"].value("fleet_bytes_per_sim_s", 0.0);
      fleet_rate_sum += rate;
      fleet_rate_max = std::max(fleet_rate_max, rate);
      ++fleet_rates;
      robots.push_back(std::move(rs));
    }
  }
  json processes = json::array();
  for (const ChildRecord& c : children_) {
    json p = {{"name", c.name}, {"pid", c.pid}};
    if (c.exit) {
      p["description"] = c.exit->ToString();
      p["clean"] = c.exit->clean();
      p["exit_code"] = c.exit->kind == process::ChildExit::Kind::kExited ? json(c.exit->exit_code)
                                                                         : json(nullptr);
      p["signal"] = c.exit->kind == process::ChildExit::Kind::kSignaled
                        ? json(SignalText(c.exit->signal_number))
                        : json(nullptr);
      p["during_mission"] = c.exited_during_mission;
      p["signaled_by_supervisor"] = c.exit->signaled_by_supervisor;
    }
    p["killed_by_test"] = c.killed_by_test;
    p["cpu_seconds"] = c.cpu_seconds ? json(*c.cpu_seconds) : json(nullptr);
    p["cpu_percent_of_wall"] =
        c.cpu_seconds ? json(100.0 * *c.cpu_seconds / WallSince(wall_start_)) : json(nullptr);
    processes.push_back(std::move(p));
  }
  const double elapsed = monitor_ ? monitor_->elapsed_s() : 0.0;
  json summary = {
      {"outcome", outcome_},
      {"failure", failure_.empty() ? json(nullptr) : json(failure_)},
      {"scenario",
       {{"source", world_.source},
        {"robots", robots_},
        {"strategy", world_.scenario.strategy},
        {"speed", world_.scenario.speed},
        {"time_limit_s", ToSeconds(world_.scenario.time_limit)},
        {"seed", world_.scenario.seed}}},
      {"dds_domain", options_.domain},
      {"mission_sim_seconds", elapsed},
      {"mission_wall_seconds", mission_wall_s_},
      {"wall_seconds", WallSince(wall_start_)},
      {"real_time_factor", mission_wall_s_ > 0 ? elapsed / mission_wall_s_ : 0.0},
      {"robots", robots},
      {"processes", processes},
      {"dds_bytes_per_robot_per_s",
       {{"fleet_mean", fleet_rates ? fleet_rate_sum / fleet_rates : 0.0},
        {"fleet_max", fleet_rate_max},
        {"note", "RobotState + MapTile payload per simulated second (robot to robot)"}}},
      {"dropped_samples", drops_.total()},
  };
  if (monitor_) {
    if (options_.gcs) {
      summary["gcs"] = {
          {"url", "http://" + options_.gcs_bind + ":" + std::to_string(gcs_port_) + "/"},
          {"data_dir", options_.out_dir + "/gcs"},
          {"mission_id", mission_id_},
          {"bundle", gcs_bundle_.empty() ? json(nullptr) : json(gcs_bundle_)}};
    }
    summary["coverage"] = monitor_->last_coverage();
    summary["coverage_percent"] = 100.0 * monitor_->last_coverage();
    summary["time_to_90_s"] = OptionalSeconds(monitor_->TimeToCoverage(0.90));
    summary["time_to_99_s"] = OptionalSeconds(monitor_->TimeToCoverage(0.99));
    summary["abort_at_s"] = monitor_->abort_time() && monitor_->start_time()
                                ? json(ToSeconds(*monitor_->abort_time() - *monitor_->start_time()))
                                : json(nullptr);
  }
  if (drops_.total() > 0) summary["dropped_summary"] = drops_.Summary();
  return summary;
}

Status Mission::WriteOutputs() {
  const std::string& dir = options_.out_dir;
  // Merged map and its accuracy against the floor plan.
  const Grid2D<uint8_t> merged = monitor_->MergedMap();
  json accuracy = nullptr;
  if (merged.limits().num_cells() > 0) {
    CARTO_RETURN_IF_ERROR(io::WriteRosMap(dir, "merged_map", merged));
    CARTO_RETURN_IF_ERROR(io::WritePng(dir + "/merged_map.png", merged));
    const io::WriteOptions classes;
    Grid2D<uint8_t> obstacles(merged.limits(), 0), free(merged.limits(), 0);
    for (size_t i = 0; i < merged.data().size(); ++i) {
      const uint8_t v = merged.data()[i];
      if (v == kUnknownCell) continue;
      if (v >= classes.occupied_min_percent) obstacles.data()[i] = 1;
      if (v <= classes.free_max_percent) free.data()[i] = 1;
    }
    evaluation::MapAccuracyOptions a;
    const double floor_res = world_.occupancy.limits().resolution();
    a.tolerance_cells =
        std::max(1, static_cast<int>(std::ceil(merged.limits().resolution() / floor_res - 1e-9)));
    const evaluation::MapAccuracy acc =
        evaluation::CompareWithFloorPlan(obstacles, free, sim::WallMask(world_.occupancy), a);
    accuracy = {{"precision", acc.precision()},
                {"recall", acc.recall()},
                {"tolerance_m", a.tolerance_cells * floor_res},
                {"mapped_obstacles", acc.mapped_obstacles},
                {"observed_walls", acc.observed_walls},
                {"resolution_m", merged.limits().resolution()}};
  } else {
    std::fprintf(stderr, "mission: no map tile arrived: no merged map\n");
  }

  // Trajectories: RobotState estimates (5 Hz) and ground truth (10 Hz).
  for (int r = 0; r < robots_; ++r) {
    const mission::RobotRecord& rec = monitor_->robot(r);
    auto write = [&](const std::vector<mission::StampedPose2>& poses, const std::string& name) {
      std::vector<io::TrajectoryPose> out;
      out.reserve(poses.size());
      for (const mission::StampedPose2& p : poses) out.push_back({ToSeconds(p.stamp), p.pose});
      return io::WriteTrajectory(dir + "/trajectories/" + RobotName(r) + "_" + name + ".txt", out);
    };
    CARTO_RETURN_IF_ERROR(write(rec.estimated, "estimated"));
    CARTO_RETURN_IF_ERROR(write(rec.truth, "truth"));
  }

  // Coverage over time.
  std::string csv = "time_s,coverage,known_cells\n";
  io::PlotSeries series;
  series.label = "merged map";
  series.markers = false;
  for (const mission::CoverageSample& s : monitor_->coverage()) {
    char line[96];
    std::snprintf(line, sizeof(line), "%.3f,%.6f,%lld\n", s.time_s, s.fraction,
                  static_cast<long long>(s.known_cells));
    csv += line;
    series.x.push_back(s.time_s);
    series.y.push_back(100.0 * s.fraction);
  }
  CARTO_RETURN_IF_ERROR(io::WriteFileAtomically(dir + "/coverage.csv", csv));
  std::vector<io::PlotSeries> plot = {series};
  if (series.x.size() >= 2) {
    for (double level : {90.0, 99.0}) {
      io::PlotSeries line;
      line.label = level == 90.0 ? "90 %" : "99 %";
      line.x = {series.x.front(), series.x.back()};
      line.y = {level, level};
      line.markers = false;
      line.dashed = true;
      line.color = std::array<uint8_t, 3>{150, 150, 150};
      plot.push_back(line);
    }
  }
  io::LinePlotOptions plot_options;
  plot_options.title = "Coverage of the reachable area, " + std::to_string(robots_) + " robots";
  plot_options.x_label = "simulated time (s)";
  plot_options.y_label = "coverage (%)";
  plot_options.y_min = 0.0;
  plot_options.y_max = 100.0;
  CARTO_RETURN_IF_ERROR(io::WriteLinePlotPng(dir + "/coverage.png", plot, plot_options));

  json summary = Summary();
  summary["map_accuracy"] = accuracy;
  summary["reachable_area_m2"] = reachable_m2_;
  // Outputs the nodes were to write, and whether they did.
  json missing = json::array();
  for (int r = 0; r < robots_; ++r) {
    for (const char* f : {"map.pgm", "map.yaml", "map.png", "trajectory.txt", "stats.json"}) {
      const std::string path = dir + "/" + RobotName(r) + "/" + f;
      if (!std::filesystem::exists(path)) missing.push_back(RobotName(r) + "/" + f);
    }
  }
  summary["missing_robot_files"] = missing;
  summary["map_agreement"] = MapAgreementJson(dir);
  CARTO_RETURN_IF_ERROR(io::WriteFileAtomically(dir + "/summary.json", summary.dump(2) + "\n"));

  std::fprintf(stderr, "mission: %s after %.0f s simulated (%.0f s wall): coverage %.1f %%",
               outcome_.c_str(), monitor_->elapsed_s(), mission_wall_s_,
               100.0 * monitor_->last_coverage());
  if (std::optional<double> t = monitor_->TimeToCoverage(0.99)) {
    std::fprintf(stderr, ", 99 %% at %.0f s", *t);
  }
  std::fprintf(stderr, "; %s/summary.json\n", dir.c_str());
  if (!missing.empty())
    std::fprintf(stderr, "mission: missing robot files: %s\n", missing.dump().c_str());
  return Status::Ok();
}

}  // namespace

int RunMission(const sim_dds::LoadedScenario& world, const MissionRunOptions& options) {
  Mission mission(world, options);
  return mission.Run();
}

}  // namespace cartomatic::apps
