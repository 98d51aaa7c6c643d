// `cartomatic gen-building --rooms 14 --seed S --out DIR`: a reproducible office
// floor (rooms along a corridor, paper §VI's planning test world) as a ROS map.
// `--wings N` stacks N such corridors joined by two spines; `--hospital-floor`
// is issue 17 §4's whole floor (sim::HospitalFloorOptions: 120 rooms, ~8,900 m²).
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "robot/apps/commands.h"
#include "robot/apps/map_loading.h"
#include "robot/sim/building_generator.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"

namespace cartomatic::apps {

void AddGenBuildingCommand(CLI::App& app, CommandRunner& runner) {
  struct Flags {
    sim::BuildingOptions building;
    std::string out;
    std::string name = "building";
    bool one_pixel_walls = false;
    bool hospital_floor = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "gen-building", "Generate an office floor: rooms with doors along a corridor (ROS map)");
  cmd->add_option("--rooms", flags->building.rooms, "Number of rooms")
      ->check(CLI::Range(1, 200))
      ->capture_default_str();
  cmd->add_option("--seed", flags->building.seed, "Seed of room sizes and doors")
      ->capture_default_str();
  cmd->add_option("--resolution", flags->building.resolution, "Metres per cell")
      ->check(CLI::Range(0.005, 1.0))
      ->capture_default_str();
  cmd->add_option("--length", flags->building.length, "Corridor length (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--wings", flags->building.wings,
                  "Parallel corridors of --rooms rooms each, joined at both ends")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  cmd->add_flag("--hospital-floor", flags->hospital_floor,
                "Issue 17's whole hospital floor: 5 wings x 24 rooms, 120 m, 0.05 m (only --seed, "
                "--name and --out apply)");
  cmd->add_flag("--one-pixel-walls", flags->one_pixel_walls, "Walls one cell thick");
  cmd->add_option("--name", flags->name, "Base name of the files")->capture_default_str();
  cmd->add_option("--out", flags->out, "Output folder (created)")->required();
  cmd->callback([flags, &runner] {
    runner.Set([flags]() -> int {
      sim::BuildingOptions options =
          flags->hospital_floor ? sim::HospitalFloorOptions(flags->building.seed) : flags->building;
      if (flags->one_pixel_walls) options.wall_cells = 1;
      const int per_side = (options.rooms + 1) / 2;
      if (options.length < per_side * options.min_room_width) {
        return ReportError(InvalidArgumentError("--length " + std::to_string(options.length) +
                                                " m cannot hold " + std::to_string(per_side) +
                                                " rooms per side of at least " +
                                                std::to_string(options.min_room_width) + " m"));
      }
      std::error_code ec;
      std::filesystem::create_directories(flags->out, ec);
      if (ec) {
        return ReportError(UnavailableError("cannot create " + flags->out + ": " + ec.message()));
      }
      const sim::Building building = sim::GenerateBuilding(options);
      if (Status s = io::WriteRosMap(flags->out, flags->name, building.occupancy); !s.ok()) {
        return ReportError(s);
      }
      const std::string png = flags->out + "/" + flags->name + ".png";
      if (Status s = io::WritePng(png, building.occupancy); !s.ok()) return ReportError(s);
      nlohmann::json rooms = nlohmann::json::array();
      for (const Eigen::Vector2d& c : building.room_centres) rooms.push_back({c.x(), c.y()});
      const nlohmann::json info = {
          {"rooms", options.rooms * options.wings},
          {"wings", options.wings},
          {"seed", options.seed},
          {"resolution", options.resolution},
          {"width", building.occupancy.width()},
          {"height", building.occupancy.height()},
          {"start", {building.start.x(), building.start.y()}},
          {"room_centres", rooms},
      };
      const std::string info_path = flags->out + "/" + flags->name + ".json";
      if (Status s = io::WriteFileAtomically(info_path, info.dump(2) + "\n"); !s.ok()) {
        return ReportError(s);
      }
      const CellCounts c = CountCells(building.occupancy);
      std::printf(
          "wrote %s/%s.{pgm,yaml,png,json}: %d x %d cells (%.2f Mpx) at %.3f m, %d rooms in %d "
          "wing(s), %lld free cells (%.0f m²)\n",
          flags->out.c_str(), flags->name.c_str(), building.occupancy.width(),
          building.occupancy.height(), building.occupancy.limits().num_cells() / 1e6,
          options.resolution, options.rooms * options.wings, options.wings,
          static_cast<long long>(c.free), c.free * options.resolution * options.resolution);
      return 0;
    });
  });
}

}  // namespace cartomatic::apps
