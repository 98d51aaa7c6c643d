#include "robot/evaluation/reference_relations.h"

#include "shared/core/status.h"

namespace cartomatic::evaluation {

std::vector<double> PathLengths(std::span<const TimedPose> reference) {
  std::vector<double> s;
  s.reserve(reference.size());
  for (size_t k = 0; k < reference.size(); ++k) {
    s.push_back(
        k == 0
            ? 0.0
            : s.back() +
                  (reference[k].pose.translation() - reference[k - 1].pose.translation()).norm());
  }
  return s;
}

std::vector<Relation> RelationsFromReference(std::span<const TimedPose> reference,
                                             double distance) {
  CARTO_CHECK(distance > 0.0);
  const std::vector<double> s = PathLengths(reference);
  std::vector<Relation> relations;
  // s is non-decreasing, so h never moves backwards as i grows: O(n) in all.
  size_t h = 0;
  for (size_t i = 0; i < reference.size(); ++i) {
    if (h <= i) h = i + 1;
    while (h < reference.size() && s[h] - s[i] < distance) ++h;
    if (h == reference.size()) break;  // Less than `distance` of path left, for later i too.
    size_t j = h;
    if (h - 1 > i && distance - (s[h - 1] - s[i]) < (s[h] - s[i]) - distance) j = h - 1;
    relations.push_back({.t1 = reference[i].t,
                         .t2 = reference[j].t,
                         .delta = Between(reference[i].pose, reference[j].pose)});
  }
  return relations;
}

}  // namespace cartomatic::evaluation
