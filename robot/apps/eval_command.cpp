// `cartomatic eval --trajectory FILE (--relations FILE | --reference LOG) [--json]`:
// SLAM accuracy by the relation metric of Kümmerle et al. 2009
// (robot/evaluation/relation_metric.h) against the benchmark's ground-truth
// relations, or against relations generated from a reference log's corrected
// poses (robot/evaluation/reference_relations.h) for logs without them.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robot/apps/commands.h"
#include "robot/evaluation/reference_relations.h"
#include "robot/evaluation/relation_metric.h"
#include "shared/io/carmen_log.h"
#include "shared/io/relations_file.h"
#include "shared/io/trajectory_file.h"

namespace cartomatic::apps {
namespace {

using evaluation::ErrorStats;
using evaluation::Relation;
using evaluation::RelationErrors;
using evaluation::TimedPose;

constexpr size_t kUnmatchedListed = 10;  // Unmatched relations named in the text output.

struct EvalFlags {
  std::string trajectory;
  std::string relations;
  std::string reference;
  std::vector<double> distances = {std::begin(evaluation::kReferenceDistances),
                                   std::end(evaluation::kReferenceDistances)};
  evaluation::EvaluationOptions options;
  bool json = false;
};

// The relations to score against, wherever they came from.
struct RelationSource {
  std::string kind;                 // "relations" or "reference".
  std::string path;                 // The file they came from.
  std::vector<Relation> relations;  // All of them, in order.
  std::vector<size_t> lines;        // Per relation: line in the relations file, or 0.
  // Reference only: relations [begin, end) are those of distances[k].
  std::vector<std::pair<size_t, size_t>> ranges;
};

// One row of the report.
struct Row {
  std::string name;  // Text label.
  std::string key;   // JSON key.
  ErrorStats stats;
};

Result<std::vector<TimedPose>> LoadTrajectory(const std::string& path) {
  Result<std::vector<io::TrajectoryPose>> read = io::ReadTrajectory(path);
  if (!read.ok()) return read.status();
  if (read->empty()) return FailedPreconditionError(path + ": the trajectory has no poses");
  std::vector<TimedPose> trajectory;
  trajectory.reserve(read->size());
  for (const io::TrajectoryPose& p : *read)
    trajectory.push_back({.t = p.timestamp, .pose = p.pose});
  return trajectory;
}

Result<RelationSource> LoadRelations(const std::string& path) {
  Result<std::vector<io::RelationRecord>> read = io::ReadRelations(path);
  if (!read.ok()) return read.status();
  if (read->empty()) return FailedPreconditionError(path + ": the file has no relations");
  RelationSource source;
  source.kind = "relations";
  source.path = path;
  for (const io::RelationRecord& r : *read) {
    source.relations.push_back({.t1 = r.t1, .t2 = r.t2, .delta = r.delta});
    source.lines.push_back(r.line);
  }
  return source;
}

Result<RelationSource> RelationsFromReferenceLog(const std::string& path,
                                                 const std::vector<double>& distances) {
  Result<io::CarmenLog> log = io::ReadCarmenLog(path);
  if (!log.ok()) return log.status();
  std::vector<TimedPose> reference;
  for (const io::LogScan& scan : log->scans) reference.push_back({scan.timestamp, scan.pose});
  RelationSource source;
  source.kind = "reference";
  source.path = path;
  for (double d : distances) {
    const std::vector<Relation> set = evaluation::RelationsFromReference(reference, d);
    source.ranges.emplace_back(source.relations.size(), source.relations.size() + set.size());
    source.relations.insert(source.relations.end(), set.begin(), set.end());
  }
  if (source.relations.empty()) {
    return FailedPreconditionError(path + ": " + std::to_string(reference.size()) +
                                   " scans, too short a path for relations of these distances");
  }
  source.lines.assign(source.relations.size(), 0);
  return source;
}

// The rows: all, local, loop, and per distance for a reference.
std::vector<Row> Rows(const EvalFlags& flags, const RelationSource& source,
                      const RelationErrors& result) {
  char local[64];
  char loop[64];
  std::snprintf(local, sizeof(local), "local (<%g s)", flags.options.loop_min_dt);
  std::snprintf(loop, sizeof(loop), "loop (>=%g s)", flags.options.loop_min_dt);
  std::vector<Row> rows = {
      {"all", "all", result.all}, {local, "local", result.local}, {loop, "loop", result.loop}};
  for (size_t k = 0; k < source.ranges.size(); ++k) {
    std::vector<evaluation::RelationError> subset;
    for (const evaluation::RelationError& e : result.errors) {
      if (e.index >= source.ranges[k].first && e.index < source.ranges[k].second) {
        subset.push_back(e);
      }
    }
    char name[64];
    std::snprintf(name, sizeof(name), "d = %g m", flags.distances[k]);
    rows.push_back({name, "", evaluation::Summarize(subset)});
  }
  return rows;
}

nlohmann::json StatsJson(const ErrorStats& s) {
  auto summary = [&](const evaluation::Summary& m) -> nlohmann::json {
    if (s.n == 0) return nullptr;  // Undefined for an empty set, not 0.
    return {{"mean", m.mean}, {"std", m.std}, {"max", m.max}};
  };
  return {{"n", s.n},
          {"translation_m", summary(s.translation_m)},
          {"rotation_deg", summary(s.rotation_deg)}};
}

void PrintJson(const EvalFlags& flags, size_t poses, const RelationSource& source,
               const RelationErrors& result, const std::vector<Row>& rows) {
  nlohmann::json unmatched = nlohmann::json::array();
  for (const evaluation::UnmatchedRelation& u : result.unmatched) {
    const Relation& r = source.relations[u.index];
    nlohmann::json entry = {{"index", u.index},
                            {"t1", r.t1},
                            {"t2", r.t2},
                            {"t1_missing", u.t1_missing},
                            {"t2_missing", u.t2_missing}};
    if (source.lines[u.index] > 0) entry["line"] = source.lines[u.index];
    unmatched.push_back(std::move(entry));
  }
  nlohmann::json j = {
      {"trajectory", {{"file", flags.trajectory}, {"poses", poses}}},
      {source.kind,
       {{"file", source.path},
        {"count", source.relations.size()},
        {"used", result.errors.size()},
        {"unmatched", result.unmatched.size()}}},
      {"options",
       {{"match_tolerance_s", flags.options.match_tolerance},
        {"loop_threshold_s", flags.options.loop_min_dt}}},
      {"unmatched", std::move(unmatched)},
  };
  for (const Row& row : rows) {
    if (!row.key.empty()) j[row.key] = StatsJson(row.stats);
  }
  if (!source.ranges.empty()) {
    j["options"]["distances_m"] = flags.distances;
    nlohmann::json by_distance = nlohmann::json::array();
    for (size_t k = 0; k < source.ranges.size(); ++k) {
      nlohmann::json entry = StatsJson(rows[3 + k].stats);
      entry["distance_m"] = flags.distances[k];
      entry["count"] = source.ranges[k].second - source.ranges[k].first;
      by_distance.push_back(std::move(entry));
    }
    j["by_distance"] = std::move(by_distance);
  }
  std::printf("%s\n", j.dump(2).c_str());
}

void PrintText(const EvalFlags& flags, size_t poses, const RelationSource& source,
               const RelationErrors& result, const std::vector<Row>& rows) {
  std::printf("trajectory  %s: %zu poses\n", flags.trajectory.c_str(), poses);
  if (source.ranges.empty()) {
    std::printf("relations   %s: %zu\n", source.path.c_str(), source.relations.size());
  } else {
    std::printf("reference   %s: %zu relations generated (", source.path.c_str(),
                source.relations.size());
    for (size_t k = 0; k < source.ranges.size(); ++k) {
      std::printf("%s%zu at %g m", k == 0 ? "" : ", ",
                  source.ranges[k].second - source.ranges[k].first, flags.distances[k]);
    }
    std::printf(" along the path)\n");
  }
  std::printf("evaluated   %zu; unmatched %zu (no trajectory pose within %g ms of t1 or t2)\n\n",
              result.errors.size(), result.unmatched.size(), 1e3 * flags.options.match_tolerance);
  std::printf("%-16s %6s  %-27s  %-27s\n", "", "", "translational error (m)",
              "rotational error (deg)");
  std::printf("%-16s %6s  %8s %8s %9s  %8s %8s %9s\n", "relations", "N", "mean", "std", "max",
              "mean", "std", "max");
  for (const Row& row : rows) {
    const ErrorStats& s = row.stats;
    if (s.n == 0) {
      std::printf("%-16s %6zu  %8s %8s %9s  %8s %8s %9s\n", row.name.c_str(), s.n, "-", "-", "-",
                  "-", "-", "-");
      continue;
    }
    std::printf("%-16s %6zu  %8.4f %8.4f %9.4f  %8.3f %8.3f %9.3f\n", row.name.c_str(), s.n,
                s.translation_m.mean, s.translation_m.std, s.translation_m.max, s.rotation_deg.mean,
                s.rotation_deg.std, s.rotation_deg.max);
  }
  if (result.unmatched.empty()) return;
  std::printf("\nunmatched relations (first %zu of %zu):\n",
              std::min(kUnmatchedListed, result.unmatched.size()), result.unmatched.size());
  for (size_t k = 0; k < result.unmatched.size() && k < kUnmatchedListed; ++k) {
    const evaluation::UnmatchedRelation& u = result.unmatched[k];
    const Relation& r = source.relations[u.index];
    const size_t line = source.lines[u.index];
    std::string where =
        line > 0 ? source.path + ":" + std::to_string(line) : "relation " + std::to_string(u.index);
    std::printf("  %s: t1 %.6f%s, t2 %.6f%s\n", where.c_str(), r.t1,
                u.t1_missing ? " (no pose)" : "", r.t2, u.t2_missing ? " (no pose)" : "");
  }
}

Status ValidateFlags(const EvalFlags& flags) {
  if (flags.relations.empty() == flags.reference.empty()) {
    return InvalidArgumentError("eval: give exactly one of --relations FILE and --reference LOG");
  }
  const evaluation::EvaluationOptions& o = flags.options;
  if (!std::isfinite(o.match_tolerance) || o.match_tolerance < 0) {
    return InvalidArgumentError("eval: --tolerance must be a non-negative number of seconds");
  }
  if (!std::isfinite(o.loop_min_dt) || o.loop_min_dt < 0) {
    return InvalidArgumentError("eval: --loop-threshold must be a non-negative number of seconds");
  }
  if (flags.distances.empty()) return InvalidArgumentError("eval: --distances is empty");
  for (double d : flags.distances) {
    if (!std::isfinite(d) || d <= 0) {
      return InvalidArgumentError("eval: --distances must be positive metres");
    }
  }
  return Status::Ok();
}

int RunEval(const EvalFlags& flags) {
  if (Status s = ValidateFlags(flags); !s.ok()) return ReportError(s);
  Result<std::vector<TimedPose>> trajectory = LoadTrajectory(flags.trajectory);
  if (!trajectory.ok()) return ReportError(trajectory.status());
  Result<RelationSource> source = flags.relations.empty()
                                      ? RelationsFromReferenceLog(flags.reference, flags.distances)
                                      : LoadRelations(flags.relations);
  if (!source.ok()) return ReportError(source.status());

  const RelationErrors result = evaluation::Evaluate(*trajectory, source->relations, flags.options);
  const std::vector<Row> rows = Rows(flags, *source, result);
  if (flags.json) {
    PrintJson(flags, trajectory->size(), *source, result, rows);
  } else {
    PrintText(flags, trajectory->size(), *source, result, rows);
  }
  if (result.errors.empty()) {
    char tolerance[32];
    std::snprintf(tolerance, sizeof(tolerance), "%g ms", 1e3 * flags.options.match_tolerance);
    return ReportError(FailedPreconditionError(
        "none of the " + std::to_string(source->relations.size()) + " relations of " +
        source->path + " has trajectory poses within " + tolerance + " of both times; is " +
        flags.trajectory + " from the same log?"));
  }
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& app, CommandRunner& runner) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "SLAM accuracy of a trajectory by relative pose errors (Kuemmerle et al. 2009)");
  cmd->add_option("--trajectory", flags->trajectory,
                  "Estimated poses: one 'timestamp x y theta' line per scan")
      ->required();
  CLI::Option* relations = cmd->add_option("--relations", flags->relations,
                                           "Ground-truth relations 't1 t2 x y z roll pitch yaw'");
  CLI::Option* reference =
      cmd->add_option("--reference", flags->reference,
                      "CARMEN log whose poses are the reference; relations are generated");
  relations->excludes(reference);
  cmd->add_option("--distances", flags->distances,
                  "With --reference: path distances of the generated relation sets (m)")
      ->capture_default_str();
  cmd->add_option("--tolerance", flags->options.match_tolerance,
                  "A relation time matches the nearest pose within this (s)")
      ->capture_default_str();
  cmd->add_option("--loop-threshold", flags->options.loop_min_dt,
                  "Relations spanning at least this are loop revisits, shorter ones local (s)")
      ->capture_default_str();
  cmd->add_flag("--json", flags->json, "Print one JSON object instead of text");
  cmd->callback([flags, &runner] { runner.Set([flags]() -> int { return RunEval(*flags); }); });
}

}  // namespace cartomatic::apps
