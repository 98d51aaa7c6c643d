// `gcs-server`: the ground control station (docs/api.md, docs/operations.md).
// Flags -> options -> wire (store, station, DDS bridge, HTTP server) -> run ->
// clean shutdown on SIGINT/SIGTERM (style §12).
//
//   gcs-server [--bind 127.0.0.1] [--port 8080] [--data-dir DIR] [--web-root web/dist]
//              [--domain D] [--config gcs.json] [--reference-area M2] [--in-memory]
//              [--map-extent XMIN,YMIN,XMAX,YMAX] [--max-map-cells N]
//
// At first start it creates DIR/token (mode 0600) and prints it once. A mission
// that was running when the server stopped is resumed from DIR/missions.db.
// Exit codes: 0 clean stop, 2 bad flags or config, 1 a runtime failure.
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

#include "gcs_server/app/gcs_bridge.h"
#include "gcs_server/app/gcs_server_options.h"
#include "gcs_server/app/station_backend.h"
#include "gcs_server/http/auth.h"
#include "gcs_server/http/foxglove_output.h"
#include "gcs_server/http/foxglove_scene.h"
#include "gcs_server/http/hub_output.h"
#include "gcs_server/http/server.h"
#include "gcs_server/station/ground_station.h"
#include "gcs_server/storage/data_folder.h"
#include "gcs_server/storage/mission_store.h"
#include "shared/core/epoch_clock.h"
#include "shared/core/exit_codes.h"
#include "shared/dds/participant.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::gcs {
namespace {

// Runs one step of the main loop; an exception is logged (the first ten,
// then one per thousand) instead of ending the process.
template <typename F>
void GuardedStep(const char* what, F&& step) {
  static uint64_t failures = 0;
  try {
    step();
    return;
  } catch (const std::exception& e) {
    if (++failures <= 10 || failures % 1000 == 0)
      std::fprintf(stderr, "gcs-server: %s threw (%llu so far): %s\n", what,
                   static_cast<unsigned long long>(failures), e.what());
  } catch (...) {
    if (++failures <= 10 || failures % 1000 == 0)
      std::fprintf(stderr, "gcs-server: %s threw (%llu so far)\n", what,
                   static_cast<unsigned long long>(failures));
  }
}

int Fail(const Status& s, int code) {
  std::fprintf(stderr, "gcs-server: error: %s\n", s.ToString().c_str());
  return code;
}

int Main(int argc, char** argv) {
  CLI::App app{"gcs-server: the Cart-O-matic ground control station"};
  GcsServerOptions f;
  f.web_root = CARTOMATIC_WEB_ROOT;
  std::string config;
  app.add_option("--config", config, "JSON file with any of the options below");
  app.add_option("--bind", f.bind, "Address to listen on (default 127.0.0.1)");
  app.add_option("--port", f.port, "TCP port (0 = any free port, printed)");
  app.add_option("--data-dir", f.data_dir, "Folder of missions.db and the operator token");
  app.add_option("--web-root", f.web_root, "The built dashboard (web/dist)");
  app.add_option("--domain", f.domain, "DDS domain id (default: $CARTOMATIC_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0, static_cast<int>(dds::kMaxDomainId)));
  app.add_option("--reference-area", f.reference_area,
                 "Reachable area of the floor plan (m², evaluation only): coverage fractions");
  app.add_flag("--in-memory", f.in_memory,
               "Keep missions in memory only (nothing survives a restart)");
  app.add_option("--io-threads", f.io_threads, "HTTP/WebSocket threads");
  app.add_option("--allow-origin", f.allow_origins,
                 "Also accept WebSocket upgrades (/api/v1/live, /foxglove) from this Origin, "
                 "exact match, e.g. https://app.foxglove.dev (repeatable)");
  app.add_option("--tick-hz", f.tick_hz, "Map tiles, coverage, alerts and a full fleet state (Hz)");
  app.add_option("--fleet-hz", f.fleet_hz,
                 "Most fleet states per second: one goes out within 1/HZ of each RobotState");
  app.add_option("--batch-window-ms", f.batch_window_ms,
                 "SQLite commit window (ms): the most a crash can lose");
  app.add_option("--map-extent", f.map_extent,
                 "The mission's area XMIN,YMIN,XMAX,YMAX (m): keyframes outside are refused");
  app.add_option("--floor-plan", f.floor_plan,
                 "ROS map YAML the start dialog shows and checks placements on (issue 17 §6)");
  app.add_option("--max-map-cells", f.max_map_cells,
                 "Cap on the global map's cells (default 16 M: 200 m x 200 m at 5 cm)");
  app.add_flag("--object-top-view", f.object_top_view,
               "Objects: confirm only once a view saw the object's top (docs/objects.md)");
  app.add_flag("--no-object-height-gate", f.no_object_height_gate,
               "Objects: fuse views whatever their heights (docs/objects.md)");
  app.add_option("--map3d-max-points", f.map3d_max_points,
                 "Cap on a map3d.ply's points (0 = none; default: docs/map3d.md)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  if (!config.empty()) {
    Result<std::string> text = io::ReadFileToString(config);
    if (!text.ok()) return Fail(text.status(), 2);
    // Flags win over the config's keys (get_option_no_throw: never throws
    // on a name that is no flag).
    const FlagGiven given = [&app](std::string_view flag) {
      const CLI::Option* option = app.get_option_no_throw(std::string(flag));
      return option != nullptr && option->count() > 0;
    };
    Result<GcsServerOptions> configured = ApplyGcsServerConfig(*text, config, f, given);
    if (!configured.ok()) return Fail(configured.status(), 2);
    f = std::move(configured).value();
  }
  if (Status s = ValidateGcsServerOptions(f); !s.ok()) return Fail(s, 2);
  std::optional<mapping::MapExtent> extent;
  if (!f.map_extent.empty()) extent = ParseMapExtent(f.map_extent).value();
  std::shared_ptr<const Grid2D<uint8_t>> floor_plan;
  if (!f.floor_plan.empty()) {
    Result<io::LoadedMap> map = io::LoadRosMap(f.floor_plan);
    if (!map.ok()) return Fail(map.status().WithContext("--floor-plan"), 2);
    floor_plan = std::make_shared<const Grid2D<uint8_t>>(std::move(map->occupancy));
  }
  if (f.domain < 0) {
    Result<uint32_t> d = dds::DomainIdFromEnvironment();
    if (!d.ok()) return Fail(d.status(), 2);
    f.domain = static_cast<int>(*d);
  }

  // The data folder holds the operator token and every mission: files 0600,
  // folders 0700, whatever the caller's umask (issue 18: missions.db was
  // world-readable). SQLite and the exports create their files under it.
  ::umask(077);
  // What existed before (an older version, a copy, another tool) is narrowed too.
  Result<DataFolderReport> secured = SecureDataFolder(f.data_dir);
  if (!secured.ok()) return Fail(secured.status().WithContext("--data-dir " + f.data_dir), 1);
  if (secured->folders_fixed + secured->files_fixed > 0) {
    std::fprintf(stderr,
                 "gcs-server: data folder %s: narrowed %d folder(s) to 0700 and %d file(s) to "
                 "0600\n",
                 f.data_dir.c_str(), secured->folders_fixed, secured->files_fixed);
  }
  // One station per data folder (harden5): a second one would resume the same
  // running mission and write its rows twice. Held until the process exits.
  std::optional<DataFolderLock> folder_lock;
  if (!f.in_memory) {
    Result<DataFolderLock> locked = LockDataFolder(f.data_dir);
    if (!locked.ok()) return Fail(locked.status(), 1);
    folder_lock.emplace(std::move(locked).value());
  }
  Result<OperatorToken> token = LoadOrCreateToken(f.data_dir);
  if (!token.ok()) return Fail(token.status(), 1);
  if (token->created) {
    // Never the token itself: stderr ends up in logs (the runner's logs/gcs.log).
    std::fprintf(stderr, "gcs-server: operator token created in %s/token (mode 0600)\n",
                 f.data_dir.c_str());
  }

  std::unique_ptr<MissionStore> store;
  if (f.in_memory) {
    store = NewMemoryMissionStore();
  } else {
    SqliteStoreOptions store_options;
    store_options.batch_window = std::chrono::milliseconds(f.batch_window_ms);
    Result<std::unique_ptr<MissionStore>> opened =
        OpenSqliteMissionStore(f.data_dir + "/missions.db", store_options);
    if (!opened.ok()) return Fail(opened.status(), 1);
    store = std::move(opened).value();
  }

  process::ShutdownSignal shutdown;  // Before any thread starts.
  Result<std::unique_ptr<GcsBridge>> bridge = GcsBridge::Create({.domain = f.domain});
  if (!bridge.ok()) return Fail(bridge.status(), 1);
  EpochClock clock;  // The station's one clock, and the timers'.
  GroundStationOptions station_options;
  station_options.reference_area_m2 = f.reference_area;
  station_options.map.extent = extent;
  station_options.floor_plan = floor_plan;
  if (f.max_map_cells > 0) station_options.map.max_cells = static_cast<size_t>(f.max_map_cells);
  if (f.map3d_max_points >= 0) {
    station_options.map3d.max_points = static_cast<size_t>(f.map3d_max_points);
  }
  station_options.objects.fusion.require_top_view = f.object_top_view;
  station_options.objects.fusion.height_gate = !f.no_object_height_gate;
  GroundStation station(
      std::move(store), [&](const MissionCommand& c) { return (*bridge)->Publish(c); }, &clock,
      station_options);
  if (Status s = station.Resume(); !s.ok()) return Fail(s, 1);

  Authenticator auth(token->token);
  ServerOptions server_options;
  server_options.bind_address = f.bind;
  server_options.port = static_cast<uint16_t>(f.port);
  server_options.web_root = f.web_root;
  server_options.io_threads = f.io_threads;
  server_options.extra_allowed_origins = f.allow_origins;
  if (!std::filesystem::exists(std::filesystem::path(f.web_root) / "index.html")) {
    std::fprintf(stderr,
                 "gcs-server: warning: no dashboard at %s (build web/ with npm run build)\n",
                 f.web_root.c_str());
  }
  const std::unique_ptr<Backend> backend = NewStationBackend(station);
  Server server(server_options, *backend, auth);
  if (Status s = server.Start(); !s.ok()) return Fail(s, 1);
  HubOutput dashboard_output(server.hub());
  // Issue 19: the Foxglove endpoint's channels beside the dashboard's.
  FoxgloveOutput foxglove_output(server.foxglove());
  TeeOutput output({&dashboard_output, &foxglove_output});
  (*bridge)->SetKeyframeTap([&foxglove_output](int robot, const Keyframe& k) {
    foxglove_output.PublishKeyframe(robot, k);
  });
  station.SetLiveSink(&output);
  if (Status s = (*bridge)->Start(&station); !s.ok()) return Fail(s, 1);
  // Issue 19: walls, rooms, objects and the 3D map on the Foxglove endpoint,
  // from their own thread (foxglove_scene.h).
  FoxgloveScene foxglove_scene(server.foxglove(), station);
  foxglove_scene.Start();
  std::fprintf(stderr, "gcs-server: listening on http://%s:%u/ (DDS domain %d)\n", f.bind.c_str(),
               server.port(), f.domain);
  std::fflush(stderr);

  // Deadlines, not sleeps of a full period, so the rates do not drift.
  const Duration tick_period = FromSeconds(1.0 / f.tick_hz);
  const Duration fleet_period = FromSeconds(1.0 / f.fleet_hz);
  Time next_tick = clock.Now() + tick_period;
  Time next_fleet = clock.Now() + fleet_period;
  while (!shutdown.WaitFor(
      std::max(Duration::zero(), std::min(next_tick, next_fleet) - clock.Now()))) {
    const Time now = clock.Now();
    // No exception ends the station's loop (issue 18 §2): logged, counted,
    // the next tick runs.
    if (now >= next_tick) {
      GuardedStep("tick", [&] { station.Tick(); });
      next_tick = std::max(next_tick + tick_period, now);
      next_fleet = now + fleet_period;
    } else if (now >= next_fleet) {
      GuardedStep("fleet", [&] { station.PublishFleetIfChanged(); });
      next_fleet = std::max(next_fleet + fleet_period, now);
    }
  }

  std::fprintf(stderr, "gcs-server: stopping\n");
  foxglove_scene.Stop();
  (*bridge)->Stop();
  server.Stop();
  station.SetLiveSink(nullptr);
  station.SetRequestSink(nullptr);
  if (Status s = station.FlushStore(); !s.ok()) return Fail(s, 1);
  std::fprintf(stderr, "gcs-server: stopped\n");
  return 0;
}

}  // namespace
}  // namespace cartomatic::gcs

int main(int argc, char** argv) { return cartomatic::gcs::Main(argc, argv); }
