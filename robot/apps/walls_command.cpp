// `cartomatic walls MAP.yaml --out DIR`: the map products of a map file
// (issue 15 §5) — DIR/walls.geojson (shared/mapping/walls.h, from the map
// alone: no keyframes, so no beam fit and every type "unknown") and
// DIR/topology.json (shared/mapping/topology.h), in the formats the station
// serves (shared/mapping/map_products.h; docs/api.md). The user-facing way to
// get walls and rooms of a map that a SLAM run wrote (`cartomatic slam`).
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "robot/apps/commands.h"
#include "robot/apps/map_loading.h"
#include "shared/io/file_util.h"
#include "shared/mapping/map_products.h"
#include "shared/mapping/topology.h"
#include "shared/mapping/walls.h"

namespace cartomatic::apps {

void AddWallsCommand(CLI::App& app, CommandRunner& runner) {
  struct Flags {
    std::string map;
    std::string out;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "walls", "Write walls.geojson and topology.json (rooms, doors) of a map file");
  cmd->add_option("map", flags->map, "ROS map YAML file")->required();
  cmd->add_option("--out", flags->out, "Folder to write walls.geojson and topology.json to")
      ->required();
  cmd->callback([flags, &runner] {
    runner.Set([flags]() -> int {
      Result<Grid2D<uint8_t>> grid = LoadOccupancy(flags->map);
      if (!grid.ok()) return ReportError(grid.status());
      const std::clock_t start = std::clock();
      Result<mapping::WallsResult> walls = mapping::ExtractWalls(*grid, {});
      if (!walls.ok()) return ReportError(walls.status());
      Result<mapping::Topology> topology = mapping::ComputeTopology(*grid);
      if (!topology.ok()) return ReportError(topology.status());
      const double cpu = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
      std::error_code ec;
      std::filesystem::create_directories(flags->out, ec);
      if (ec) {
        return ReportError(UnavailableError("cannot create " + flags->out + ": " + ec.message()));
      }
      const std::string walls_path = flags->out + "/walls.geojson";
      const std::string topology_path = flags->out + "/topology.json";
      if (Status s = io::WriteFileAtomically(walls_path, mapping::WallsGeoJson(*walls)); !s.ok()) {
        return ReportError(s);
      }
      if (Status s = io::WriteFileAtomically(
              topology_path, mapping::TopologyJson(*topology, /*version=*/1, /*final=*/true));
          !s.ok()) {
        return ReportError(s);
      }
      double length = 0.0;
      for (const mapping::Wall& w : walls->walls) length += w.length();
      std::printf("walls     %zu, %.1f m -> %s\n", walls->walls.size(), length, walls_path.c_str());
      std::printf("topology  %zu spaces, %zu doors -> %s\n", topology->spaces.size(),
                  topology->doors.size(), topology_path.c_str());
      std::printf("cpu       %.3f s\n", cpu);
      return 0;
    });
  });
}

}  // namespace cartomatic::apps
