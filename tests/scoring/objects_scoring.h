// Scores a mission's objects.json against the simulated world's objects
// (ground truth, evaluation only; issue 16 targets, docs/objects.md). One
// scoring for the 3-robot mission test (tests/mission_products_test.cpp) and the
// 5-robot benchmark (tests/bench/objects_mission_bench.cpp):
//  - the *confirmed* objects are matched to the nearest true object within its
//    footprint radius + 0.15 m: real (the entry nearest to its true object,
//    whatever the list's order), counted twice (another entry on an object
//    that has a nearer one) or spurious; class and position error of the real
//    ones;
//  - recall is over the objects the robots' true trajectories (one pose a
//    simulated second) had in the camera's field of view within 4.3 m,
//    unoccluded (an exact ray cast), from two places at least 0.5 m apart —
//    what the station's confirmation rule needs.
#ifndef CARTOMATIC_TESTS_SCORING_OBJECTS_SCORING_H_
#define CARTOMATIC_TESTS_SCORING_OBJECTS_SCORING_H_

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robot/sim/world3d.h"
#include "shared/core/status.h"

namespace cartomatic::scoring {

// viewpoints[i]: the places (robot positions) from which world object i was in
// view. Reads `<trajectories_dir>/robot_<r>_truth.txt` for r in [0, robots):
// kNotFound naming the robot whose trajectory is missing.
Result<std::vector<std::vector<Eigen::Vector2d>>> ObjectViewpoints(
    const sim::World3D& world, const std::string& trajectories_dir, int robots);

struct ObjectScore {
  int real = 0;            // Confirmed entries on a true object, first on it.
  int twice = 0;           // Confirmed entries on an object already claimed.
  int spurious = 0;        // Confirmed entries on no true object.
  int class_right = 0;     // Real entries with the true class.
  int tentative = 0;       // Entries not confirmed (not scored).
  int tentative_real = 0;  // Of those, on a true object.
  int in_view = 0;         // True objects seen from two places >= 0.5 m apart.
  int found = 0;           // Of those, claimed by a confirmed entry.
  double error_sum = 0.0;  // Position error of the real entries (m).
  double error_max = 0.0;

  int confirmed() const { return real + twice + spurious; }
  double precision() const { return confirmed() > 0 ? double(real) / confirmed() : 0.0; }
  double recall() const { return in_view > 0 ? double(found) / in_view : 0.0; }
  double class_share() const { return real > 0 ? double(class_right) / real : 0.0; }
  double position_error() const { return real > 0 ? error_sum / real : 0.0; }
};

// Scores doc["objects"] (docs/api.md "objects.json"); prints each spurious and
// twice-counted entry to stdout with the nearest true object, so that a
// failing run says which. verbose: every confirmed real entry too (its
// position error, class, size against the true object's) and each object in
// view from two places that no confirmed entry claimed.
ObjectScore ScoreObjects(const nlohmann::json& doc, const std::vector<sim::WorldObject>& truth,
                         const std::vector<std::vector<Eigen::Vector2d>>& viewpoints,
                         bool verbose = false);

}  // namespace cartomatic::scoring

#endif  // CARTOMATIC_TESTS_SCORING_OBJECTS_SCORING_H_
