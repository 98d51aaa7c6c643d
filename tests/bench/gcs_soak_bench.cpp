// Soak of one ground station (issue 18 §7): repeated missions through the same
// station and the same SQLite store for several simulated hours, recording per
// mission the process's RSS, its open file descriptors, the database's size
// and the latency of the operator's REST requests, and asserting that none of
// them grows beyond a stated bound per simulated hour.
//
//   gcs_soak_bench [--hours 4] [--mission-minutes 10] [--robots 3]
//                  [--rss-mb-per-hour 16] [--db-mb-per-hour 64] [--p99-ms 500]
//                  [--data-dir DIR] [--json FILE]
//
// The station is the real one (GroundStation with its pose graph, the SQLite
// store with its writer thread, the HTTP layer's HandleRequest over
// NewStationBackend, bearer-authenticated), in this process, on a manual
// clock: simulated time advances by 0.5 s per step, with a station tick per
// step, each robot's RobotState every step and a keyframe every 2 s (a room
// of 6 m x 4 m seen from a pose on a 20 m x 12 m lattice, so every mission maps
// the same building). Each mission is started with POST /api/v1/missions and
// ends when its robots report `done` after --mission-minutes; the operator
// polls GET /api/v1/fleet, /missions and /missions/{id} every simulated
// second and downloads the mission's map.png and events.json at its end.
//
// Bounds (exit 1, the breach printed):
//   - open file descriptors: never more than after the first mission + 2;
//   - RSS: growth from the end of the first simulated hour (the pose graph's,
//     SQLite's and the allocator's caches warm) to the end of the run <=
//     --rss-mb-per-hour x its simulated hours (at least one hour's allowance);
//     with less than two simulated hours, from the end of the first mission;
//   - database: bytes per simulated hour <= --db-mb-per-hour, and the last
//     mission's bytes <= 1.5 x the first's (storage linear in missions);
//   - request latency: p99 of every hour's requests <= --p99-ms (generous: a
//     loaded 2-core machine; the figure that matters is recorded, not asserted).
// The smoke run (CTest gcs_soak_bench_smoke) is 0.2 simulated hours of
// 2-minute missions; the long runs for the record are the default, 4 hours.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcs_server/app/station_backend.h"
#include "gcs_server/http/auth.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/room_scan.h"
#include "gcs_server/storage/mission_store.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";

double RssMb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1.0;
}

int OpenFds() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd")) ++n;
  return n - 1;  // The iterator's own.
}

uint64_t DbBytes(const std::string& dir) {
  uint64_t total = 0;
  for (const char* name : {"missions.db", "missions.db-wal", "missions.db-shm"}) {
    std::error_code ec;
    const auto size = fs::file_size(dir + "/" + name, ec);
    if (!ec) total += size;
  }
  return total;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

struct MissionFigures {
  int index = 0;
  int64_t id = 0;
  double hours = 0.0;  // Simulated hours at its end.
  double rss_mb = 0.0;
  int fds = 0;
  uint64_t db_bytes = 0;
  int requests = 0;
  double p50_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
  std::vector<double> latencies_ms;
  std::string state;
};

class Soak {
 public:
  Soak(std::unique_ptr<MissionStore> store, int robots)
      : station_(
            std::move(store), [](const MissionCommand&) { return Status::Ok(); }, &clock_),
        backend_(NewStationBackend(station_)),
        auth_(kToken),
        robots_(robots) {}

  // Returns false (printed) on an unexpected answer.
  bool RunMission(int index, double minutes, MissionFigures* fig) {
    for (int r = 0; r < robots_; ++r) State(r, RobotMode::kIdle);
    station_.Tick();
    HttpResponse started =
        Call(http::verb::post, "/api/v1/missions", R"({"time_limit_s": 7200})", &fig->latencies_ms);
    if (started.result_int() != 201) {
      std::fprintf(stderr, "soak: mission %d: POST /api/v1/missions: %u %s\n", index,
                   started.result_int(), started.body().c_str());
      return false;
    }
    fig->id = json::parse(started.body()).at("id").get<int64_t>();
    const std::string base = "/api/v1/missions/" + std::to_string(fig->id);
    const int steps = static_cast<int>(minutes * 60.0 / kStep);
    for (int step = 0; step < steps; ++step) {
      Advance();
      for (int r = 0; r < robots_; ++r) {
        State(r, RobotMode::kExploring);
        if (step % 4 == r % 4) AddKeyframe(r);
      }
      station_.Tick();
      if (step % 2 == 0) {
        for (const std::string& path :
             {std::string("/api/v1/fleet"), std::string("/api/v1/missions"), base}) {
          if (Call(http::verb::get, path, "", &fig->latencies_ms).result_int() != 200) {
            std::fprintf(stderr, "soak: mission %d: GET %s failed\n", index, path.c_str());
            return false;
          }
        }
      }
    }
    for (int r = 0; r < robots_; ++r) State(r, RobotMode::kDone);
    for (int k = 0; k < 20 && station_.live_mission(); ++k) {
      Advance();
      for (int r = 0; r < robots_; ++r) State(r, RobotMode::kDone);
      station_.Tick();
    }
    if (station_.live_mission()) {
      std::fprintf(stderr, "soak: mission %d did not end when its robots were done\n", index);
      return false;
    }
    (void)station_.FlushStore();
    for (const char* file : {"/map.png", "/events.json"}) {
      if (Call(http::verb::get, base + file, "", &fig->latencies_ms).result_int() != 200) {
        std::fprintf(stderr, "soak: mission %d: GET %s%s failed\n", index, base.c_str(), file);
        return false;
      }
    }
    HttpResponse info = Call(http::verb::get, base, "", nullptr);
    fig->state = json::parse(info.body()).value("state", "?");
    return true;
  }

  double hours() const { return sim_s_ / 3600.0; }
  GroundStation& station() { return station_; }

 private:
  static constexpr double kStep = 0.5;  // Simulated seconds per step.

  void Advance() {
    sim_s_ += kStep;
    clock_.Advance(std::chrono::milliseconds(500));
  }
  void State(int robot, RobotMode mode) {
    RobotStatus s;
    s.robot = robot;
    s.mode = mode;
    s.stamp = TimeFromSeconds(sim_s_);
    s.pose = At(robot, seq_[robot]);
    station_.OnRobotState(s);
  }
  Pose2 At(int robot, uint32_t seq) const {
    const uint32_t cell = (seq * 7 + static_cast<uint32_t>(robot) * 13) % 60;
    return Pose2(2.0 + 2.0 * (cell % 10), 1.5 + 2.0 * (cell / 10), 0.0);
  }
  void AddKeyframe(int robot) {
    Keyframe k;
    k.seq = seq_[robot]++;
    k.stamp = TimeFromSeconds(sim_s_);
    k.pose = At(robot, k.seq);
    k.scan = testing::RoomScan(k.pose, 6, 4);
    k.scan.stamp = k.stamp;
    station_.OnKeyframe(robot, k);
  }
  HttpResponse Call(http::verb verb, const std::string& target, const std::string& body,
                    std::vector<double>* latencies_ms) {
    HttpRequest request{verb, target, 11};
    request.set(http::field::host, "127.0.0.1:8080");
    request.set(http::field::authorization, std::string("Bearer ") + kToken);
    if (!body.empty()) request.set(http::field::content_type, "application/json");
    request.body() = body;
    request.prepare_payload();
    RequestContext context{*backend_, auth_, options_, "127.0.0.1:40000"};
    const auto t0 = std::chrono::steady_clock::now();
    HttpResponse response = HandleRequest(request, context);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (latencies_ms) latencies_ms->push_back(ms);
    return response;
  }

  ManualClock clock_{TimeFromSeconds(1.77e9)};
  GroundStation station_;
  std::unique_ptr<Backend> backend_;
  Authenticator auth_;
  HandlerOptions options_;
  int robots_;
  double sim_s_ = 0.0;
  uint32_t seq_[64] = {};
};

int Main(int argc, char** argv) {
  CLI::App app{"Soak of one ground station: repeated missions for simulated hours"};
  double hours = 4.0;
  double mission_minutes = 10.0;
  int robots = 3;
  double rss_mb_per_hour = 16.0;
  double db_mb_per_hour = 64.0;
  double p99_ms = 500.0;
  std::string data_dir;
  std::string json_out;
  app.add_option("--hours", hours, "Simulated hours")->check(CLI::Range(0.05, 100.0));
  app.add_option("--mission-minutes", mission_minutes, "Simulated minutes per mission")
      ->check(CLI::Range(0.5, 120.0));
  app.add_option("--robots", robots, "Robots per mission")->check(CLI::Range(1, 16));
  app.add_option("--rss-mb-per-hour", rss_mb_per_hour, "Bound on RSS growth per simulated hour");
  app.add_option("--db-mb-per-hour", db_mb_per_hour, "Bound on database growth per hour");
  app.add_option("--p99-ms", p99_ms, "Bound on each hour's request p99 (wall ms)");
  app.add_option("--data-dir", data_dir, "Folder for missions.db (default: a fresh temp folder)");
  app.add_option("--json", json_out, "Write the figures as JSON to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const bool own_dir = data_dir.empty();
  if (own_dir) {
    data_dir = (fs::temp_directory_path() / ("gcs_soak_" + std::to_string(::getpid()))).string();
    fs::remove_all(data_dir);
  }
  fs::create_directories(data_dir);
  Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(data_dir + "/missions.db");
  if (!store.ok()) {
    std::fprintf(stderr, "soak: %s\n", store.status().ToString().c_str());
    return 1;
  }
  const auto wall0 = std::chrono::steady_clock::now();
  auto soak_owner = std::make_unique<Soak>(std::move(store).value(), robots);
  Soak& soak = *soak_owner;
  std::vector<MissionFigures> missions;
  uint64_t db_before = DbBytes(data_dir);
  std::printf("%4s %6s %8s %5s %9s %8s %8s %8s %8s  %s\n", "#", "hours", "rss_MB", "fds", "db_MB",
              "requests", "p50_ms", "p99_ms", "max_ms", "state");
  bool ok = true;
  for (int i = 0; soak.hours() + 1e-9 < hours; ++i) {
    MissionFigures fig;
    fig.index = i;
    if (!soak.RunMission(i, mission_minutes, &fig)) {
      ok = false;
      break;
    }
    fig.hours = soak.hours();
    fig.rss_mb = RssMb();
    fig.fds = OpenFds();
    fig.db_bytes = DbBytes(data_dir);
    fig.requests = static_cast<int>(fig.latencies_ms.size());
    fig.p50_ms = Percentile(fig.latencies_ms, 0.50);
    fig.p99_ms = Percentile(fig.latencies_ms, 0.99);
    fig.max_ms = Percentile(fig.latencies_ms, 1.0);
    std::printf("%4d %6.2f %8.1f %5d %9.2f %8d %8.2f %8.2f %8.2f  %s\n", i, fig.hours, fig.rss_mb,
                fig.fds, fig.db_bytes / 1e6, fig.requests, fig.p50_ms, fig.p99_ms, fig.max_ms,
                fig.state.c_str());
    std::fflush(stdout);
    if (fig.state != "finished") {
      std::fprintf(stderr, "soak: mission %d ended %s, not finished\n", i, fig.state.c_str());
      ok = false;
    }
    missions.push_back(std::move(fig));
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (missions.size() < 2) {
    std::fprintf(stderr, "soak: fewer than two missions ran\n");
    ok = false;
  }

  json report = {{"hours", hours},
                 {"mission_minutes", mission_minutes},
                 {"robots", robots},
                 {"wall_s", wall_s}};
  if (ok) {
    const MissionFigures& first = missions.front();
    const MissionFigures& last = missions.back();
    // fds: flat.
    int max_fds = 0;
    for (const MissionFigures& m : missions) max_fds = std::max(max_fds, m.fds);
    if (max_fds > first.fds + 2) {
      std::fprintf(stderr, "soak: open fds grew from %d to %d\n", first.fds, max_fds);
      ok = false;
    }
    // RSS: per hour after the warm-up (the first hour, or the first mission).
    const MissionFigures* base = &first;
    for (const MissionFigures& m : missions) {
      if (m.hours <= 1.0 + 1e-9 && hours >= 2.0) base = &m;
    }
    // Allowed: the bound per hour over at least one hour (RSS moves by a few MB
    // between missions with the allocator's and SQLite's caches, so a run of
    // minutes is held to one hour's allowance, not to a rate over minutes).
    const double span_h = last.hours - base->hours;
    const double rss_rate = (last.rss_mb - base->rss_mb) / std::max(1e-9, span_h);
    if (last.rss_mb - base->rss_mb > rss_mb_per_hour * std::max(1.0, span_h)) {
      std::fprintf(stderr,
                   "soak: RSS grew %.1f MB per simulated hour (%.1f -> %.1f MB), bound %.1f\n",
                   rss_rate, base->rss_mb, last.rss_mb, rss_mb_per_hour);
      ok = false;
    }
    // Database: linear in missions, bounded per hour.
    const double first_bytes = static_cast<double>(first.db_bytes - db_before);
    const double last_bytes = static_cast<double>(last.db_bytes) -
                              static_cast<double>(missions[missions.size() - 2].db_bytes);
    const double db_rate = (static_cast<double>(last.db_bytes - db_before) / 1e6) / last.hours;
    if (db_rate > db_mb_per_hour || last_bytes > 1.5 * first_bytes + 64 * 1024) {
      std::fprintf(stderr,
                   "soak: database %.2f MB per simulated hour (bound %.1f); first mission %.0f "
                   "bytes, last %.0f\n",
                   db_rate, db_mb_per_hour, first_bytes, last_bytes);
      ok = false;
    }
    // Latency: each hour's p99.
    json hours_json = json::array();
    // A mission counts in the hour it ends in (one that ends at 1.000 h in hour 1).
    auto hour_of = [](double h) { return std::max(0, static_cast<int>(std::ceil(h - 1e-6)) - 1); };
    for (int h = 0; h <= hour_of(last.hours); ++h) {
      std::vector<double> lat;
      for (const MissionFigures& m : missions) {
        if (hour_of(m.hours) == h) {
          lat.insert(lat.end(), m.latencies_ms.begin(), m.latencies_ms.end());
        }
      }
      const double p99 = Percentile(lat, 0.99);
      const double p50 = Percentile(lat, 0.50);
      std::printf("hour %d: %zu requests, p50 %.2f ms, p99 %.2f ms\n", h + 1, lat.size(), p50, p99);
      hours_json.push_back(
          {{"hour", h + 1}, {"requests", lat.size()}, {"p50_ms", p50}, {"p99_ms", p99}});
      if (p99 > p99_ms) {
        std::fprintf(stderr, "soak: hour %d: request p99 %.1f ms, bound %.1f\n", h + 1, p99,
                     p99_ms);
        ok = false;
      }
    }
    std::printf(
        "soak: %zu missions, %.2f simulated hours in %.1f s wall; RSS %.1f -> %.1f MB "
        "(%.2f MB/h after warm-up), fds %d -> %d, database %.2f MB (%.2f MB/h)\n",
        missions.size(), last.hours, wall_s, first.rss_mb, last.rss_mb, rss_rate, first.fds,
        last.fds, last.db_bytes / 1e6, db_rate);
    report["rss_mb_per_hour"] = rss_rate;
    report["db_mb_per_hour"] = db_rate;
    report["per_hour"] = hours_json;
  }
  json rows = json::array();
  for (const MissionFigures& m : missions) {
    rows.push_back({{"mission", m.id},
                    {"hours", m.hours},
                    {"rss_mb", m.rss_mb},
                    {"fds", m.fds},
                    {"db_bytes", m.db_bytes},
                    {"requests", m.requests},
                    {"p50_ms", m.p50_ms},
                    {"p99_ms", m.p99_ms},
                    {"max_ms", m.max_ms},
                    {"state", m.state}});
  }
  report["missions"] = rows;
  report["ok"] = ok;
  if (!json_out.empty()) std::ofstream(json_out) << report.dump(2) << "\n";
  soak_owner.reset();  // The station and its store closed before the folder goes.
  if (own_dir) {
    std::error_code ec;
    fs::remove_all(data_dir, ec);
  }
  std::printf("%s\n", ok ? "soak: every bound held" : "soak: FAILED");
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic::gcs

int main(int argc, char** argv) { return cartomatic::gcs::Main(argc, argv); }
