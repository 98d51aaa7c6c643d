#include "robot/mission_run/mission_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "robot/evaluation/map_accuracy.h"
#include "robot/evaluation/map_agreement.h"
#include "robot/sim/world.h"
#include "shared/core/map_tiles.h"
#include "shared/dds/topic_traits.h"
#include "shared/io/file_util.h"
#include "shared/io/line_plot.h"
#include "shared/io/ros_map.h"
#include "shared/io/trajectory_file.h"

namespace cartomatic::mission_run {
namespace {

using nlohmann::json;

std::string RobotName(int robot) { return "robot_" + std::to_string(robot); }

std::string SignalText(int signal) {
  const char* abbrev = sigabbrev_np(signal);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal);
}

json OptionalSeconds(const std::optional<double>& s) { return s ? json(*s) : json(nullptr); }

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

// How much the robots' own maps disagree (issue 5 §3): every pair of the
// full-resolution maps the nodes wrote, compared in the mission frame
// (evaluation/map_agreement.h). A robot without a map is left out.
json MapAgreementJson(const std::string& dir) {
  std::vector<std::pair<int, Grid2D<uint8_t>>> maps;
  for (int r = 0;; ++r) {
    const std::string yaml = dir + "/" + RobotName(r) + "/map.yaml";
    if (!std::filesystem::exists(dir + "/" + RobotName(r))) break;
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

json RobotSummary(const MissionReportInput& in, int robot) {
  const mission::MissionMonitor& monitor = in.supervisor->monitor();
  const mission::RobotRecord& rec = monitor.robot(robot);
  const ChildRecord* child = nullptr;
  for (const ChildRecord* c : in.processes) {
    if (c->role == ChildRecord::Role::kRobot && c->robot == robot) child = c;
  }
  const mission::TrajectoryError error = monitor.TrajectoryErrorOf(robot);
  json out = {
      {"robot", robot},
      {"final_state", rec.lost ? "lost" : std::string(RobotModeName(rec.mode))},
      {"last_reported_state", std::string(RobotModeName(rec.mode))},
      {"detail", rec.detail},
      {"lost", rec.lost},
      {"lost_reason", rec.lost_reason},
      {"silences", rec.silences},  // Writer liveliness lapses, each ended or turned lost.
      {"returns", rec.returns},    // Lost for a silence, then taken back by a report.
      {"distance_m", rec.distance_estimated},
      {"distance_truth_m", rec.distance_truth},
      {"trajectory_pairs", error.pairs},
      {"trajectory_rmse_m", error.pairs ? json(error.rmse) : json(nullptr)},
      {"trajectory_max_error_m", error.pairs ? json(error.max) : json(nullptr)},
      {"localisation",
       {{"state", std::string(LocalisationStateName(rec.localisation))},
        {"losses", rec.losses},
        {"time_lost_s", rec.time_lost_s},
        {"time_degraded_s", rec.time_degraded_s},
        {"worst_quality", rec.worst_quality},
        {"first_lost_at_s", rec.first_lost_at && monitor.start_time()
                                ? json(ToSeconds(*rec.first_lost_at - *monitor.start_time()))
                                : json(nullptr)},
        {"recovered", rec.losses > 0 && rec.localisation != LocalisationState::kLost}}},
      // Issue 14 §3: the Kinect's calibration at the mission's start.
      {"calibration",
       {{"state", std::string(CalibrationStateName(rec.calibration))},
        {"residual_m", rec.calibration_residual}}},
      {"finished_after_s", rec.final_at && monitor.start_time()
                               ? json(ToSeconds(*rec.final_at - *monitor.start_time()))
                               : json(nullptr)},
  };
  // DDS bytes: the node's own count (stats.json, over its simulated and wall
  // lifetime); what the mission received from it otherwise (a node killed
  // before writing its stats).
  const json stats = ReadJsonFile(in.out_dir + "/" + RobotName(robot) + "/stats.json");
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
    const double sim_s = monitor.elapsed_s();
    const double mission_wall_s = in.supervisor->mission_wall_seconds();
    uint64_t fleet = 0;
    json topics = json::object();
    for (const auto& [topic, entry] : (*in.received)[robot].topics) {
      fleet += entry.bytes;
      topics[topic] = {{"bytes", entry.bytes}, {"samples", entry.samples}};
    }
    dds_out = {{"source", "received by the mission (no stats.json)"},
               {"simulated_seconds", sim_s},
               {"fleet_bytes_per_sim_s", sim_s > 0 ? fleet / sim_s : 0.0},
               {"fleet_bytes_per_wall_s", mission_wall_s > 0 ? fleet / mission_wall_s : 0.0},
               {"topics", topics}};
    if (child && child->cpu_seconds) out["cpu_seconds"] = *child->cpu_seconds;
  }
  out["dds"] = dds_out;
  if (monitor.abort_time()) {
    const Time abort = *monitor.abort_time();
    out["abort"] = {
        {"aborted_after_s",
         rec.aborted_at ? json(ToSeconds(*rec.aborted_at - abort)) : json(nullptr)},
        {"moved_after_abort_m", monitor.MovementAfter(robot, abort)},
        {"moved_after_1s_m", monitor.MovementAfter(robot, abort + std::chrono::seconds(1))},
    };
  }
  return out;
}

json ProcessSummary(const ChildRecord& c, double wall_seconds) {
  json p = {{"name", c.name}, {"pid", c.pid}};
  if (c.exit) {
    p["description"] = c.exit->ToString();
    p["clean"] = c.exit->clean();
    p["exit_code"] =
        c.exit->kind == process::ChildExit::Kind::kExited ? json(c.exit->exit_code) : json(nullptr);
    p["signal"] = c.exit->kind == process::ChildExit::Kind::kSignaled
                      ? json(SignalText(c.exit->signal_number))
                      : json(nullptr);
    p["during_mission"] = c.exited_during_mission;
    p["signaled_by_supervisor"] = c.exit->signaled_by_supervisor;
  }
  p["killed_by_test"] = c.killed_by_test;
  p["cpu_seconds"] = c.cpu_seconds ? json(*c.cpu_seconds) : json(nullptr);
  p["cpu_percent_of_wall"] =
      c.cpu_seconds ? json(100.0 * *c.cpu_seconds / wall_seconds) : json(nullptr);
  p["peak_rss_mib"] = c.peak_rss_mib ? json(*c.peak_rss_mib) : json(nullptr);
  return p;
}

// The merged map, and its accuracy against the floor plan (null without a map).
Result<json> WriteMergedMap(const MissionReportInput& in) {
  const Grid2D<uint8_t> merged = in.supervisor->monitor().MergedMap();
  if (merged.limits().num_cells() == 0) return json(nullptr);
  const std::string& dir = in.out_dir;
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
  const Grid2D<uint8_t>& floor = in.world->occupancy;
  const double floor_res = floor.limits().resolution();
  a.tolerance_cells =
      std::max(1, static_cast<int>(std::ceil(merged.limits().resolution() / floor_res - 1e-9)));
  const evaluation::MapAccuracy acc =
      evaluation::CompareWithFloorPlan(obstacles, free, sim::WallMask(floor), a);
  return json{{"precision", acc.precision()},
              {"recall", acc.recall()},
              {"tolerance_m", a.tolerance_cells * floor_res},
              {"mapped_obstacles", acc.mapped_obstacles},
              {"observed_walls", acc.observed_walls},
              {"resolution_m", merged.limits().resolution()}};
}

// RobotState estimates (5 Hz) and ground truth (10 Hz), one file each per robot.
Status WriteTrajectories(const MissionReportInput& in) {
  const mission::MissionMonitor& monitor = in.supervisor->monitor();
  for (int r = 0; r < monitor.num_robots(); ++r) {
    const mission::RobotRecord& rec = monitor.robot(r);
    auto write = [&](const std::vector<mission::StampedPose2>& poses, const std::string& name) {
      std::vector<io::TrajectoryPose> out;
      out.reserve(poses.size());
      for (const mission::StampedPose2& p : poses) out.push_back({ToSeconds(p.stamp), p.pose});
      return io::WriteTrajectory(in.out_dir + "/trajectories/" + RobotName(r) + "_" + name + ".txt",
                                 out);
    };
    CARTO_RETURN_IF_ERROR(write(rec.estimated, "estimated"));
    CARTO_RETURN_IF_ERROR(write(rec.truth, "truth"));
  }
  return Status::Ok();
}

// Coverage over time: coverage.csv and coverage.png with the 90 and 99 % lines.
Status WriteCoverage(const MissionReportInput& in) {
  const mission::MissionMonitor& monitor = in.supervisor->monitor();
  std::string csv = "time_s,coverage,known_cells\n";
  io::PlotSeries series;
  series.label = "merged map";
  series.markers = false;
  for (const mission::CoverageSample& s : monitor.coverage()) {
    char line[96];
    std::snprintf(line, sizeof(line), "%.3f,%.6f,%lld\n", s.time_s, s.fraction,
                  static_cast<long long>(s.known_cells));
    csv += line;
    series.x.push_back(s.time_s);
    series.y.push_back(100.0 * s.fraction);
  }
  CARTO_RETURN_IF_ERROR(io::WriteFileAtomically(in.out_dir + "/coverage.csv", csv));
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
  plot_options.title =
      "Coverage of the reachable area, " + std::to_string(monitor.num_robots()) + " robots";
  plot_options.x_label = "simulated time (s)";
  plot_options.y_label = "coverage (%)";
  plot_options.y_min = 0.0;
  plot_options.y_max = 100.0;
  return io::WriteLinePlotPng(in.out_dir + "/coverage.png", plot, plot_options);
}

}  // namespace

void ReceivedBytes::Add(std::string_view topic, size_t bytes) {
  auto it = topics.find(topic);
  if (it == topics.end()) it = topics.emplace(std::string(topic), dds::BytesCounter::Entry{}).first;
  ++it->second.samples;
  it->second.bytes += bytes;
}

json MissionSummary(const MissionReportInput& in) {
  const mission::MissionSupervisor& supervisor = *in.supervisor;
  const mission::MissionMonitor& monitor = supervisor.monitor();
  const sim::Scenario& scenario = in.world->scenario;
  json robots = json::array();
  std::string lost_now, lost_before;
  for (int r = 0; r < monitor.num_robots(); ++r) {
    const mission::RobotRecord& rec = monitor.robot(r);
    std::string& list = rec.localisation == LocalisationState::kLost ? lost_now : lost_before;
    if (rec.localisation == LocalisationState::kLost || rec.losses > 0) {
      list += (list.empty() ? "" : ", ") + std::to_string(r);
    }
  }
  double fleet_rate_sum = 0.0, fleet_rate_max = 0.0;
  int fleet_rates = 0;
  for (int r = 0; r < monitor.num_robots(); ++r) {
    json rs = RobotSummary(in, r);
    const double rate = rs["dds"].value("fleet_bytes_per_sim_s", 0.0);
    fleet_rate_sum += rate;
    fleet_rate_max = std::max(fleet_rate_max, rate);
    ++fleet_rates;
    robots.push_back(std::move(rs));
  }
  json processes = json::array();
  for (const ChildRecord* c : in.processes) {
    processes.push_back(ProcessSummary(*c, in.wall_seconds));
  }
  const double elapsed = monitor.elapsed_s();
  const double mission_wall_s = supervisor.mission_wall_seconds();
  const std::optional<mission::MissionOutcome> outcome = supervisor.outcome();
  json summary = {
      {"outcome", outcome ? std::string(mission::MissionOutcomeName(*outcome)) : "not started"},
      {"failure", in.failure.empty() ? json(nullptr) : json(in.failure)},
      {"scenario",
       {{"source", in.world->source},
        {"robots", scenario.robots},
        {"strategy", scenario.strategy},
        {"speed", scenario.speed},
        {"time_limit_s", ToSeconds(scenario.time_limit)},
        {"seed", scenario.seed}}},
      {"dds_domain", in.domain},
      {"mission_sim_seconds", elapsed},
      {"mission_wall_seconds", mission_wall_s},
      {"wall_seconds", in.wall_seconds},
      {"real_time_factor", mission_wall_s > 0 ? elapsed / mission_wall_s : 0.0},
      {"robots", robots},
      {"processes", processes},
      {"dds_bytes_per_robot_per_s",
       {{"fleet_mean", fleet_rates ? fleet_rate_sum / fleet_rates : 0.0},
        {"fleet_max", fleet_rate_max},
        {"note", "RobotState + MapTile payload per simulated second (robot to robot)"}}},
      {"dropped_samples", in.drops->total()},
  };
  if (in.station) {
    summary["gcs"] = {
        {"url", in.station->url},
        {"data_dir", in.station->data_dir},
        {"mission_id", supervisor.mission_id()},
        {"bundle", in.station->bundle.empty() ? json(nullptr) : json(in.station->bundle)},
        {"restarts", in.station->restarts},
        {"crashes", in.station->crashes}};
    json robots = json::array();
    for (const auto& k : in.station->keyframes) {
      const auto final_count = in.station->final_recorded.find(k.robot);
      robots.push_back(
          {{"robot", k.robot},
           {"recorded", k.recorded},
           {"stored", k.stored},
           {"missing", k.missing},
           {"final", final_count == in.station->final_recorded.end() ? json(nullptr)
                                                                     : json(final_count->second)}});
    }
    const bool complete = !in.station->keyframes.empty() && in.station->keyframes_complete;
    summary["gcs"]["keyframes"] = {
        {"robots", robots},
        {"complete", complete},
        {"in_map", in.station->keyframes_in_map},
        {"refused", in.station->keyframes_refused},
        {"final_map", in.station->final_map},
        {"note", in.station->keyframes.empty() ? "the station did not report its keyframes"
                 : !complete ? "MISSING keyframes: the station's final map lacks some"
                 : in.station->final_map
                     ? "every keyframe each robot recorded is stored and in the final map"
                     : "every keyframe each robot recorded is stored; the final map was not "
                       "complete when it was downloaded"}};
    if (const auto& late = in.station->late) {
      auto optional = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
      summary["gcs"]["late"] = {{"started_s", late->started_s},
                                {"adopted", late->adopted_t.has_value()},
                                {"adopted_t", optional(late->adopted_t)},
                                {"caught_up_s", optional(late->caught_up_s)},
                                {"caught_up_wall_s", optional(late->caught_up_wall_s)}};
    }
  }
  // A mission whose robots lost track does not pass as a success: coverage
  // and map then say nothing about the map's truth (docs/node.md).
  summary["localisation_verdict"] =
      !lost_now.empty()
          ? "robots " + lost_now + " lost and not relocalised: their maps and poses are wrong"
      : !lost_before.empty() ? "robots " + lost_before + " were lost and relocalised"
                             : "every robot kept track";
  summary["localisation_ok"] = lost_now.empty();
  // Coverage is what the robots that kept track mapped: a lost robot's tiles
  // are at wrong places (issue 13: a run with robots 6-46 m off claimed
  // 99.8 %). coverage_all_robots counts them too.
  const double trusted = monitor.TrustedCoverage();
  summary["coverage"] = trusted;
  summary["coverage_percent"] = 100.0 * trusted;
  summary["coverage_all_robots"] = monitor.last_coverage();
  summary["time_to_90_s"] = OptionalSeconds(monitor.TimeToCoverage(0.90));
  summary["time_to_99_s"] = OptionalSeconds(monitor.TimeToCoverage(0.99));
  summary["abort_at_s"] = monitor.abort_time() && monitor.start_time()
                              ? json(ToSeconds(*monitor.abort_time() - *monitor.start_time()))
                              : json(nullptr);
  if (in.drops->total() > 0) summary["dropped_summary"] = in.drops->Summary();
  return summary;
}

Result<ReportResult> WriteMissionReport(const MissionReportInput& in) {
  CARTO_CHECK(in.supervisor->monitor().started());
  const std::string& dir = in.out_dir;
  ReportResult result;
  Result<json> accuracy = WriteMergedMap(in);
  if (!accuracy.ok()) return accuracy.status();
  result.merged_map = !accuracy->is_null();
  CARTO_RETURN_IF_ERROR(WriteTrajectories(in));
  CARTO_RETURN_IF_ERROR(WriteCoverage(in));

  json summary = MissionSummary(in);
  summary["map_accuracy"] = *accuracy;
  summary["reachable_area_m2"] = in.reachable_m2;
  // Outputs the nodes were to write, and whether they did.
  json missing = json::array();
  for (int r = 0; r < in.supervisor->monitor().num_robots(); ++r) {
    for (const char* f : {"map.pgm", "map.yaml", "map.png", "trajectory.txt", "stats.json"}) {
      const std::string name = RobotName(r) + "/" + f;
      if (!std::filesystem::exists(dir + "/" + name)) {
        missing.push_back(name);
        result.missing_robot_files.push_back(name);
      }
    }
  }
  summary["missing_robot_files"] = missing;
  summary["map_agreement"] = MapAgreementJson(dir);
  CARTO_RETURN_IF_ERROR(io::WriteFileAtomically(dir + "/summary.json", summary.dump(2) + "\n"));
  return result;
}

}  // namespace cartomatic::mission_run
