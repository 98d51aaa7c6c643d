// Sequential RANSAC's bookkeeping, shared by the line and the plane
// extraction: a fit made on the still-unexplained points takes its inliers
// out of them.
//
// Pure.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_INLIER_SPLIT_H_
#define CARTOMATIC_ROBOT_PERCEPTION_INLIER_SPLIT_H_

#include <cstddef>
#include <utility>
#include <vector>

namespace cartomatic::perception {

// `inliers` index the points listed by `remaining` (indices into the original
// points); on return they index the original points, and `remaining` keeps
// only the points that are not inliers, in their order.
inline void TakeInliers(std::vector<int>* inliers, std::vector<int>* remaining) {
  std::vector<bool> taken(remaining->size(), false);
  for (int& i : *inliers) {
    taken[static_cast<size_t>(i)] = true;
    i = (*remaining)[static_cast<size_t>(i)];
  }
  std::vector<int> next;
  for (size_t k = 0; k < remaining->size(); ++k) {
    if (!taken[k]) next.push_back((*remaining)[k]);
  }
  *remaining = std::move(next);
}

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_INLIER_SPLIT_H_
