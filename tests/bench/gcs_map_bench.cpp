// `gcs_map_bench`: rebuilds a stored mission's global map from its keyframes
// (as the station does live, shared/mapping/global_map.h) and scores it
// against the floor plan (robot/evaluation map accuracy: wall precision and
// recall within one cell). The station's map options are measured here, on
// the keyframes of a real run, instead of guessed.
//
//   gcs_map_bench --db out/demo/gcs/missions.db --mission 1 --floor-plan hospital_section.yaml
//                 [--resolution 0.05] [--hit-gap 0.1] [--grazing-cells 1] [--png map.png]
//                 [--json]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "gcs_server/station/store_rows.h"
#include "gcs_server/storage/mission_store.h"
#include "robot/evaluation/map_accuracy.h"
#include "robot/sim/world.h"
#include "shared/io/ros_map.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {
namespace {

int Main(int argc, char** argv) {
  CLI::App app{"gcs_map_bench: the station's global map of a stored mission vs the floor plan"};
  std::string db, floor_plan, png;
  int64_t mission = 1;
  mapping::GlobalMapOptions options;
  bool as_json = false;
  app.add_option("--db", db, "missions.db of a ground station")->required();
  app.add_option("--mission", mission, "Mission id");
  app.add_option("--floor-plan", floor_plan, "ROS map YAML of the floor plan")->required();
  app.add_option("--resolution", options.resolution, "Global map cell size (m)");
  app.add_option("--hit-gap", options.insertion.hit_free_gap,
                 "Free space stops this short of a return (m)");
  app.add_option("--grazing-cells", options.insertion.grazing_free_cells,
                 "...and grazing beams this many cells off the surface (0 = off)");
  app.add_option("--png", png, "Write the rebuilt map here");
  app.add_flag("--json", as_json, "JSON output");
  CLI11_PARSE(app, argc, argv);

  Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db);
  if (!store.ok()) return std::fprintf(stderr, "%s\n", store.status().ToString().c_str()), 1;
  Result<std::vector<KeyframeRow>> keyframes = (*store)->Keyframes(mission);
  if (!keyframes.ok())
    return std::fprintf(stderr, "%s\n", keyframes.status().ToString().c_str()), 1;
  Result<io::LoadedMap> plan = io::LoadRosMap(floor_plan);
  if (!plan.ok()) return std::fprintf(stderr, "%s\n", plan.status().ToString().c_str()), 1;

  std::vector<KeyframeRow> ordered = std::move(keyframes).value();
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  mapping::GlobalMap map(options);
  const auto t0 = std::chrono::steady_clock::now();
  for (const KeyframeRow& k : ordered) (void)map.Insert(KeyframeOfRow(k), k.t);
  const double insert_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Grid2D<uint8_t> encoded = map.Encoded();
  const io::WriteOptions classes;
  Grid2D<uint8_t> obstacles(encoded.limits(), 0), free(encoded.limits(), 0);
  for (size_t i = 0; i < encoded.data().size(); ++i) {
    const uint8_t v = encoded.data()[i];
    if (v == kUnknownCell) continue;
    obstacles.data()[i] = v >= classes.occupied_min_percent ? 1 : 0;
    free.data()[i] = v <= classes.free_max_percent ? 1 : 0;
  }
  evaluation::MapAccuracyOptions accuracy_options;
  const double plan_res = plan->occupancy.limits().resolution();
  accuracy_options.tolerance_cells =
      std::max(1, static_cast<int>(std::ceil(options.resolution / plan_res - 1e-9)));
  const evaluation::MapAccuracy acc = evaluation::CompareWithFloorPlan(
      obstacles, free, sim::WallMask(plan->occupancy), accuracy_options);
  if (!png.empty()) {
    if (Status s = io::WritePng(png, encoded); !s.ok())
      std::fprintf(stderr, "%s\n", s.ToString().c_str());
  }
  const nlohmann::json out{{"keyframes", ordered.size()},
                           {"resolution_m", options.resolution},
                           {"hit_free_gap_m", options.insertion.hit_free_gap},
                           {"grazing_free_cells", options.insertion.grazing_free_cells},
                           {"insert_s", insert_s},
                           {"explored_m2", map.ExploredArea()},
                           {"precision", acc.precision()},
                           {"recall", acc.recall()},
                           {"tolerance_m", accuracy_options.tolerance_cells * plan_res}};
  if (as_json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "%zu keyframes in %.2f s; resolution %.3f m, hit gap %.2f m, grazing %.1f cells: wall "
        "precision %.3f, recall %.3f (tolerance %.2f m), explored %.1f m2\n",
        ordered.size(), insert_s, options.resolution, options.insertion.hit_free_gap,
        options.insertion.grazing_free_cells, acc.precision(), acc.recall(),
        accuracy_options.tolerance_cells * plan_res, map.ExploredArea());
  }
  return 0;
}

}  // namespace
}  // namespace cartomatic::gcs

int main(int argc, char** argv) { return cartomatic::gcs::Main(argc, argv); }
