#include "robot/evaluation/relation_metric.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::evaluation {
namespace {

Summary SummarizeValues(const std::vector<double>& values) {
  Summary s;
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) {
    sum += v;
    s.max = std::max(s.max, v);
  }
  s.mean = sum / static_cast<double>(values.size());
  double squares = 0.0;  // Two passes: no cancellation for small spreads around a large mean.
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(squares / static_cast<double>(values.size()));
  return s;
}

}  // namespace

std::optional<Pose2> PoseAt(std::span<const TimedPose> trajectory, double t, double tolerance) {
  const auto after = std::lower_bound(trajectory.begin(), trajectory.end(), t,
                                      [](const TimedPose& p, double time) { return p.t < time; });
  const TimedPose* best = nullptr;
  if (after != trajectory.begin()) best = &*(after - 1);
  if (after != trajectory.end() && (best == nullptr || after->t - t < t - best->t)) {
    best = &*after;
  }
  if (best == nullptr || std::abs(best->t - t) > tolerance) return std::nullopt;
  return best->pose;
}

ErrorStats Summarize(std::span<const RelationError> errors) {
  std::vector<double> translations;
  std::vector<double> rotations;
  translations.reserve(errors.size());
  rotations.reserve(errors.size());
  for (const RelationError& e : errors) {
    translations.push_back(e.translation);
    rotations.push_back(RadToDeg(e.rotation));
  }
  return ErrorStats{.n = errors.size(),
                    .translation_m = SummarizeValues(translations),
                    .rotation_deg = SummarizeValues(rotations)};
}

RelationErrors Evaluate(std::span<const TimedPose> trajectory, std::span<const Relation> relations,
                        const EvaluationOptions& options) {
  CARTO_CHECK(options.match_tolerance >= 0.0 && options.loop_min_dt >= 0.0);
  std::vector<TimedPose> sorted(trajectory.begin(), trajectory.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const TimedPose& a, const TimedPose& b) { return a.t < b.t; });

  RelationErrors result;
  std::vector<RelationError> local;
  std::vector<RelationError> loop;
  for (size_t k = 0; k < relations.size(); ++k) {
    const Relation& r = relations[k];
    const std::optional<Pose2> p1 = PoseAt(sorted, r.t1, options.match_tolerance);
    const std::optional<Pose2> p2 = PoseAt(sorted, r.t2, options.match_tolerance);
    if (!p1 || !p2) {
      result.unmatched.push_back({.index = k, .t1_missing = !p1, .t2_missing = !p2});
      continue;
    }
    // Kümmerle et al. 2009: e = δ ⊖ δ* = (δ*)^-1 · δ with δ = P1^-1 · P2.
    const Pose2 delta = Between(*p1, *p2);
    const Pose2 e = r.delta.inverse() * delta;
    const RelationError error{.index = k,
                              .translation = e.translation().norm(),
                              .rotation = std::abs(e.theta()),
                              .loop = std::abs(r.t2 - r.t1) >= options.loop_min_dt};
    result.errors.push_back(error);
    (error.loop ? loop : local).push_back(error);
  }
  result.all = Summarize(result.errors);
  result.local = Summarize(local);
  result.loop = Summarize(loop);
  return result;
}

}  // namespace cartomatic::evaluation
