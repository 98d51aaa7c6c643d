// `cartomatic map-info MAP.yaml [--json]`: size, resolution and cell counts.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "robot/apps/commands.h"
#include "robot/apps/map_loading.h"

namespace cartomatic::apps {

void AddMapInfoCommand(CLI::App& app, CommandRunner& runner) {
  struct Flags {
    std::string map;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("map-info", "Print size, resolution and cell counts of a map");
  cmd->add_option("map", flags->map, "ROS map YAML file")->required();
  cmd->add_flag("--json", flags->json, "Print JSON instead of text");
  cmd->callback([flags, &runner] {
    runner.Set([flags]() -> int {
      Result<Grid2D<uint8_t>> grid = LoadOccupancy(flags->map);
      if (!grid.ok()) return ReportError(grid.status());
      const MapLimits& l = grid->limits();
      const CellCounts c = CountCells(*grid);
      const double total = static_cast<double>(l.num_cells());
      if (flags->json) {
        nlohmann::json j = {
            {"map", flags->map},
            {"width", l.width()},
            {"height", l.height()},
            {"resolution", l.resolution()},
            {"origin", {l.origin().x(), l.origin().y()}},
            {"size_m", {l.width() * l.resolution(), l.height() * l.resolution()}},
            {"cells", {{"free", c.free}, {"occupied", c.occupied}, {"unknown", c.unknown}}},
        };
        std::printf("%s\n", j.dump(2).c_str());
      } else {
        std::printf("map         %s\n", flags->map.c_str());
        std::printf("size        %d x %d cells, %.2f x %.2f m\n", l.width(), l.height(),
                    l.width() * l.resolution(), l.height() * l.resolution());
        std::printf("resolution  %.4f m/cell\n", l.resolution());
        std::printf("origin      (%.3f, %.3f) m\n", l.origin().x(), l.origin().y());
        std::printf("free        %lld (%.1f%%)\n", static_cast<long long>(c.free),
                    100.0 * c.free / total);
        std::printf("occupied    %lld (%.1f%%)\n", static_cast<long long>(c.occupied),
                    100.0 * c.occupied / total);
        std::printf("unknown     %lld (%.1f%%)\n", static_cast<long long>(c.unknown),
                    100.0 * c.unknown / total);
      }
      return 0;
    });
  });
}

}  // namespace cartomatic::apps
