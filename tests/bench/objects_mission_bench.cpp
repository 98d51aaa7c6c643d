// The objects of a 5-robot mission over DDS (issue 16 targets, docs/objects.md;
// DDS domain 78 by default): `cartomatic mission` with the simulator, five
// minirex-node processes with the Kinect on and the build's detector
// (bin/objects_model.yml), and the ground station fusing their ObjectDetection
// samples, in a generated building with >= 30 objects of >= 6 classes. Scored
// from the mission's outputs against the scenario's world (ground truth,
// evaluation only), as tests/mission_products_test.cpp's 3-robot case is:
//  - the bundle's objects.json: its *confirmed* objects (docs/objects.md
//    "Confirmation") matched to the world's objects within the object's
//    footprint radius + 0.15 m: precision, objects counted twice, class
//    correct, position error (footprint centre);
//  - recall over the objects the robots' true trajectories (1 s apart) had in
//    the camera's field of view within 4.3 m, unoccluded (an exact ray cast),
//    from two places at least 0.5 m apart;
//  - detections' bandwidth per robot (each robot's stats.json "objects":
//    average and peak bytes per mission second);
//  - the station's fusion rate (objects.json stats) and the detector's CPU
//    time per RGB-D frame on the robot (stats.json "objects".cpu_ms_per_frame).
//
// `objects_mission_bench [--robots N] [--rooms N] [--building-seed S]
//  [--mission-seconds S] [--domain D] [--out DIR] [--node-config FILE]
//  [--station-config FILE] [--check] [--rescore]
//  [--world-only] [--verbose]`. The smoke run
// (CTest objects_mission_bench_smoke): --mission-seconds 30 --check (the
// thresholds below, loose: 30 s of mission see a few objects); the long run
// (on demand): --mission-seconds 300 (figures in docs/benchmarks.md).
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/objects.h"
#include "shared/core/rgbd.h"
#include "shared/io/file_util.h"
#include "shared/process/process_group.h"
#include "tests/scoring/objects_scoring.h"

namespace cartomatic {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct Flags {
  int robots = 5;
  int rooms = 8;
  uint64_t building_seed = 11;
  double mission_seconds = 300.0;
  int domain = 78;
  std::string out = "objects_mission_bench_out";
  // --node-config: passed to `cartomatic mission` (minirex-node --config), e.g.
  // {"objects": {"lidar_veto_beams": 0}} to measure a rule's share.
  std::string node_config;
  // --station-config: passed to `cartomatic mission` (gcs-server --config),
  // e.g. {"object_top_view": true} to measure a station rule's share.
  std::string station_config;
  bool check = false;
  // --rescore: score the mission already in --out (same flags) instead of
  // running it again: lockstep missions are reproducible, so a change of the
  // scoring or its printout needs no new mission.
  bool rescore = false;
  // --world-only: print the building's objects per class and stop (no
  // mission): to find building seeds with >= 30 objects of >= 6 classes.
  bool world_only = false;
  // --verbose: every confirmed real entry and every missed object too.
  bool verbose = false;
  // --check: regression bounds of the smoke run (30 s of mission).
  double min_precision = 0.75;
  int min_in_view = 3;
  double min_recall = 0.5;
  double min_class = 0.7;
  double max_position_error = 0.2;
};

bool ParseFlags(int argc, char** argv, Flags* f) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--check") {
      f->check = true;
      continue;
    }
    if (a == "--rescore") {
      f->rescore = true;
      continue;
    }
    if (a == "--verbose") {
      f->verbose = true;
      continue;
    }
    if (a == "--world-only") {
      f->world_only = true;
      continue;
    }
    if (k + 1 >= argc) {
      std::fprintf(stderr, "objects_mission_bench: flag '%s' wants a value\n", a.c_str());
      return false;
    }
    const std::string v = argv[++k];
    if (a == "--out") {
      f->out = v;
      continue;
    }
    if (a == "--node-config") {
      f->node_config = fs::absolute(v).string();
      continue;
    }
    if (a == "--station-config") {
      f->station_config = fs::absolute(v).string();
      continue;
    }
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (*end != '\0' || !(x > 0.0)) {
      std::fprintf(stderr, "objects_mission_bench: flag '%s' wants a positive number, not '%s'\n",
                   a.c_str(), v.c_str());
      return false;
    }
    if (a == "--robots") {
      f->robots = static_cast<int>(x);
    } else if (a == "--rooms") {
      f->rooms = static_cast<int>(x);
    } else if (a == "--building-seed") {
      f->building_seed = static_cast<uint64_t>(x);
    } else if (a == "--mission-seconds") {
      f->mission_seconds = x;
    } else if (a == "--domain") {
      f->domain = static_cast<int>(x);
    } else {
      std::fprintf(stderr,
                   "usage: objects_mission_bench [--robots N] [--rooms N] [--building-seed S] "
                   "[--mission-seconds S] [--domain D] [--out DIR] [--node-config FILE] [--check] "
                   "[--rescore] [--world-only] [--verbose]\n(unknown "
                   "flag "
                   "'%s')\n",
                   a.c_str());
      return false;
    }
  }
  return true;
}

std::string Shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  pclose(pipe);
  return out;
}

int Fail(const std::string& what) {
  std::fprintf(stderr, "objects_mission_bench: %s\n", what.c_str());
  return 1;
}

int Run(const Flags& f) {
  const std::string bin = fs::read_symlink("/proc/self/exe").parent_path().string();
  if (!fs::exists(bin + "/objects_model.yml")) {
    return Fail(bin + "/objects_model.yml is missing: build the target objects_model");
  }
  const std::string out = fs::absolute(f.out).string();
  if (f.rescore && !fs::exists(out + "/mission/summary.json")) {
    return Fail("--rescore: no mission in " + out + " (mission/summary.json)");
  }
  if (!f.rescore && !f.world_only) {
    fs::remove_all(out);
    fs::create_directories(out);
  }
  const json scenario = {{"building",
                          {{"rooms", f.rooms},
                           {"length", 4.8 * ((f.rooms + 1) / 2) + 2.0},
                           {"resolution", 0.05},
                           {"seed", f.building_seed},
                           {"wall_cells", 3}}},
                         {"robots", f.robots},
                         {"speed", 0.0},
                         {"seed", 1},
                         {"time_limit_s", f.mission_seconds + 60.0},
                         {"strategy", "minpos"},
                         {"rgbd", {{"rate_hz", 2}, {"width", 160}, {"height", 120}}}};
  if (f.world_only) fs::create_directories(out);
  const std::string scenario_path = out + "/objects_scenario.json";
  if (!io::WriteFileAtomically(scenario_path, scenario.dump(2)).ok()) {
    return Fail("cannot write " + scenario_path);
  }
  // The world first: the building must hold what the issue asks for.
  Result<sim::Scenario> loaded = sim_dds::LoadScenarioFile(scenario_path);
  if (!loaded.ok()) return Fail(loaded.status().ToString());
  Result<sim_dds::LoadedScenario> world = sim_dds::LoadScenarioWorld(*loaded);
  if (!world.ok()) return Fail(world.status().ToString());
  if (world->world3d == nullptr) return Fail("the scenario has no 3D world");
  const sim::World3D& w = *world->world3d;
  const std::vector<sim::WorldObject>& truth = w.objects();
  std::set<std::string> classes;
  for (const sim::WorldObject& o : truth) classes.insert(o.class_name);
  std::printf("building seed %llu: %d rooms, %zu objects of %zu classes; %d robots, %.0f s\n",
              static_cast<unsigned long long>(f.building_seed), f.rooms, truth.size(),
              classes.size(), f.robots, f.mission_seconds);
  if (f.world_only) {
    std::map<std::string, int> per_class;
    for (const sim::WorldObject& o : truth) ++per_class[o.class_name];
    for (const auto& [name, n] : per_class) std::printf("  %s %d\n", name.c_str(), n);
    if (f.verbose) {
      for (const sim::WorldObject& o : truth) {
        std::printf("  object %s at (%.2f, %.2f) yaw %.2f, %.2f x %.2f x %.2f m\n",
                    o.class_name.c_str(), o.position.x(), o.position.y(), o.yaw, o.size.x(),
                    o.size.y(), o.size.z());
      }
    }
    return 0;
  }

  std::vector<std::string> argv = {bin + "/cartomatic",
                                   "mission",
                                   "--scenario",
                                   scenario_path,
                                   "--abort-after",
                                   std::to_string(f.mission_seconds),
                                   "--out",
                                   out + "/mission",
                                   "--domain",
                                   std::to_string(f.domain),
                                   "--lockstep-timeout",
                                   "30"};
  if (!f.node_config.empty()) {
    argv.push_back("--node-config");
    argv.push_back(f.node_config);
  }
  if (!f.station_config.empty()) {
    argv.push_back("--station-config");
    argv.push_back(f.station_config);
  }
  double wall_s = 0.0;  // Of the mission (0 with --rescore).
  if (!f.rescore) {
    const auto t0 = std::chrono::steady_clock::now();
    process::ProcessGroup group;
    Result<pid_t> pid = group.Spawn({.name = "mission", .argv = argv, .log_path = out + "/log"});
    if (!pid.ok()) return Fail(pid.status().ToString());
    // A generous cap (a loaded 2-core machine): the mission ends on its own
    // budget of simulated time.
    const auto exit =
        group.WaitAny(std::chrono::seconds(static_cast<int>(60 + 20 * f.mission_seconds)));
    if (!exit) {
      group.StopAll(std::chrono::seconds(20));
      return Fail("cartomatic mission did not end in time; log: " + out + "/log");
    }
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  Result<std::string> summary_text = io::ReadFileToString(out + "/mission/summary.json");
  if (!summary_text.ok()) return Fail("no summary.json; log: " + out + "/log");
  const json summary = json::parse(*summary_text, nullptr, false);
  if (!summary.contains("gcs") || !summary["gcs"]["bundle"].is_string()) {
    return Fail("the mission wrote no station bundle; log: " + out + "/log");
  }
  const std::string bundle = summary["gcs"]["bundle"];
  const json doc = json::parse(Shell("unzip -p '" + bundle + "' '*/objects.json'"), nullptr, false);
  if (!doc.is_object() || !doc["objects"].is_array()) {
    return Fail("objects.json is not in " + bundle + " or not JSON");
  }

  // Which objects came into view from two places, and the confirmed objects
  // against the world (tests/scoring/objects_scoring.h).
  Result<std::vector<std::vector<Eigen::Vector2d>>> viewpoints =
      scoring::ObjectViewpoints(w, out + "/mission/trajectories", f.robots);
  if (!viewpoints.ok()) return Fail(viewpoints.status().ToString());
  const scoring::ObjectScore score = scoring::ScoreObjects(doc, truth, *viewpoints, f.verbose);
  const int confirmed = score.confirmed();
  const double precision = score.precision();
  const double recall = score.recall();
  const double class_share = score.class_share();
  const double position = score.position_error();
  const int real = score.real, twice = score.twice, spurious = score.spurious;
  const int tentative = score.tentative, tentative_real = score.tentative_real;
  const int found = score.found, in_view = score.in_view;
  const double error_max = score.error_max;
  std::printf(
      "objects.json: %d confirmed (%d real, %d twice, %d spurious), %d tentative (%d on a real "
      "object); precision %.3f, recall %.3f (%d of %d in view from two places), class %.3f, "
      "position error mean %.3f m (max %.3f m); wall %.1f s\n",
      confirmed, real, twice, spurious, tentative, tentative_real, precision, recall, found,
      in_view, class_share, position, error_max, wall_s);
  const json& stats = doc["stats"];
  std::printf("station: %lld detections, %lld fused, %lld ignored, last fusion %.2f ms (%.0f /s)\n",
              stats.value("detections", 0LL), stats.value("views_fused", 0LL),
              stats.value("views_ignored", 0LL), stats.value("last_fusion_ms", 0.0),
              stats.value("views_per_second", 0.0));
  double worst_peak = 0.0;
  for (int r = 0; r < f.robots; ++r) {
    Result<std::string> text =
        io::ReadFileToString(out + "/mission/robot_" + std::to_string(r) + "/stats.json");
    if (!text.ok()) return Fail("robot " + std::to_string(r) + "'s stats.json is missing");
    const json s = json::parse(*text, nullptr, false);
    if (!s.is_object() || !s["objects"].is_object()) {
      return Fail("robot " + std::to_string(r) + "'s stats.json has no \"objects\"");
    }
    const json& o = s["objects"];
    worst_peak = std::max(worst_peak, o.value("peak_bytes_per_s", 0.0));
    std::printf(
        "robot %d: %lld detections sent (%lld crops), %.0f B/s average, %.0f B/s peak; detector "
        "%lld frames, %.1f ms CPU a frame; %lld candidates, %lld not sent (%lld by the LIDAR "
        "veto, %lld by the LIDAR's wall extent, %lld fragments, %lld slivers, %lld undersized)\n",
        r, o.value("sent", 0LL), o.value("crops_sent", 0LL), o.value("average_bytes_per_s", 0.0),
        o.value("peak_bytes_per_s", 0.0), o.value("frames", 0LL), o.value("cpu_ms_per_frame", 0.0),
        o.value("candidates", 0LL), o.value("rejected", 0LL), o.value("lidar_vetoed", 0LL),
        o.value("wall_vetoed", 0LL), o.value("fragments", 0LL), o.value("slivers", 0LL),
        o.value("undersized", 0LL));
  }

  if (!f.check) return 0;
  bool ok = true;
  const auto expect = [&](bool c, const char* what, double value, double limit) {
    if (!c) {
      std::printf("CHECK FAILED: %s %.3f (limit %.3f)\n", what, value, limit);
      ok = false;
    }
  };
  expect(truth.size() >= 30 && classes.size() >= 6, "objects in the building",
         static_cast<double>(truth.size()), 30);
  expect(in_view >= f.min_in_view, "objects in view", in_view, f.min_in_view);
  expect(precision >= f.min_precision, "precision", precision, f.min_precision);
  expect(twice == 0, "objects counted twice", twice, 0);
  expect(recall >= f.min_recall, "recall", recall, f.min_recall);
  expect(class_share >= f.min_class, "class correct", class_share, f.min_class);
  expect(position <= f.max_position_error, "position error", position, f.max_position_error);
  std::printf("%s\n", ok ? "check passed" : "check FAILED");
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic

int main(int argc, char** argv) {
  cartomatic::Flags f;
  if (!cartomatic::ParseFlags(argc, argv, &f)) return 2;
  return cartomatic::Run(f);
}
