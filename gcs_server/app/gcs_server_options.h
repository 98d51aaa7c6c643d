// The options of `gcs-server` (style §2: one options struct, one parse function
// next to it) and the parse of its `--config` file, pure (no file, no flag
// parser): the main reads the file and says which flags were given; this
// turns the text into options or an error naming the key (issue 18 §5, fuzzed
// by tests/fuzz/gcs_config_fuzz.cpp).
#ifndef CARTOMATIC_GCS_SERVER_APP_GCS_SERVER_OPTIONS_H_
#define CARTOMATIC_GCS_SERVER_APP_GCS_SERVER_OPTIONS_H_

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/status.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

struct GcsServerOptions {
  std::string bind = "127.0.0.1";     // Address to listen on.
  int port = 8080;                    // TCP port, 0..65535 (0 = any free port).
  std::string data_dir = "gcs-data";  // Folder of missions.db and the operator token.
  std::string web_root;               // The built dashboard; the main's default is web/dist.
  int domain = -1;                    // DDS domain id; -1 = $CARTOMATIC_DDS_DOMAIN or 0.
  double reference_area = 0.0;        // Reachable area (m², evaluation only); 0 = none.
  bool in_memory = false;             // Missions in memory only: nothing survives a restart.
  int io_threads = 2;                 // HTTP/WebSocket threads, 1..64.
  double tick_hz = 10.0;              // Tiles, coverage, alerts, full fleet state, [1/60, 100].
  double fleet_hz = 50.0;             // Most fleet states per second, [1/60, 1000].
  int batch_window_ms = 200;          // SQLite commit window (ms): the most a crash can lose.
  std::string map_extent;             // "XMIN,YMIN,XMAX,YMAX" (m); empty = only the cell cap.
  // Issue 17 §6: a ROS map YAML; placements are checked on it and the start
  // dialog shows it. Empty = none (the launcher checks placements alone).
  std::string floor_plan;
  double max_map_cells = 0;  // Cap on the global map's cells; 0 = GlobalMapOptions'.
  // Issue 19 leftovers: WebSocket origins accepted besides the default rule,
  // e.g. the Foxglove web app's https://app.foxglove.dev (docs/operations.md).
  std::vector<std::string> allow_origins;
  // Issue 14 §4: points in a map3d.ply; -1 = StationMap3dOptions' default, 0 = no cap.
  double map3d_max_points = -1;
  // objects12, to measure the station's object rules (docs/objects.md): turn
  // on the top-view requirement (off by default) / off the height gate.
  bool object_top_view = false;
  bool no_object_height_gate = false;
};

// True when the flag (its long name, "--data-dir") was given on the command
// line: its config key is then skipped (flags win).
using FlagGiven = std::function<bool(std::string_view flag)>;

// Applies a `--config` file's text (`source` names it in errors) to `options`,
// which hold the defaults and the flags. The text is one JSON object whose keys
// are the flags' long names with '_' for '-' ("data_dir"; "allow_origin" takes
// a string or an array of strings, "in_memory", "object_top_view" and
// "no_object_height_gate" a boolean). Returns the options
// or INVALID_ARGUMENT naming the source and the key: not JSON, not an object,
// an unknown key, a wrong type, an integer beyond 32 bits, a domain id outside
// 0..232. Ranges are ValidateGcsServerOptions's, for flags and config alike.
Result<GcsServerOptions> ApplyGcsServerConfig(std::string_view text, std::string_view source,
                                              GcsServerOptions options, const FlagGiven& given);

// The range of every option, whether it came from a flag or the config; the
// error names the flag ("--port must be 0..65535").
Status ValidateGcsServerOptions(const GcsServerOptions& options);

// Issue 18 §2: the mission's area "XMIN,YMIN,XMAX,YMAX" in metres, each within
// 10 km, from the runner (the floor plan's limits with a margin) or the operator.
Result<mapping::MapExtent> ParseMapExtent(std::string_view text);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_GCS_SERVER_OPTIONS_H_
