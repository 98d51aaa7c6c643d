// Walls against the ground truth (issue 15 targets): the share of the true
// wall length found, the share of the extracted length on a true wall, the
// mean line offset and the type correct by length. Faces and walls are
// sampled every `step` metres; a sample matches a segment of the other set
// with the same facing (normals within max_angle) within max_offset.
// Only true faces the map observed count (the free cell in front of them is
// known), so a partial exploration is scored on what it explored.
#ifndef CARTOMATIC_ROBOT_EVALUATION_WALL_EVALUATION_H_
#define CARTOMATIC_ROBOT_EVALUATION_WALL_EVALUATION_H_

#include <Eigen/Core>
#include <map>
#include <span>
#include <string>

#include "shared/core/grid2d.h"
#include "shared/mapping/walls.h"

namespace cartomatic::evaluation {

struct TrueWall {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // Unit, into free space.
  std::string type;                                  // shared/core/wall_types.h.
};

struct WallScoreOptions {
  double step = 0.02;            // Sampling (m).
  double max_offset = 0.10;      // A sample within this of a segment matches (m).
  double max_angle = 0.20;       // Normals within this (rad).
  double min_face_length = 0.3;  // Shorter true faces (door jambs) are not scored (m).
  int free_percent = 25;         // Map cells at or below: observed free.
};

struct WallScore {
  double true_length = 0.0;       // Observed true faces (m).
  double found_length = 0.0;      // Of it, within reach of an extracted wall.
  double extracted_length = 0.0;  // Every extracted wall.
  double on_true_length = 0.0;    // Of it, on a true face.
  double mean_offset = 0.0;       // Mean distance of the on-true samples to their face's line (m).
  double typed_correct_length = 0.0;  // On-true length whose type is the face's.
  std::map<std::string, double> true_length_by_type;
  std::map<std::string, double> correct_length_by_type;  // Extracted on-true length typed right.
  std::map<std::string, double> on_true_length_by_type;  // Extracted on-true length, by true type.

  double found_share() const { return true_length > 0 ? found_length / true_length : 0.0; }
  double precision() const {
    return extracted_length > 0 ? on_true_length / extracted_length : 0.0;
  }
  double type_accuracy() const {
    return on_true_length > 0 ? typed_correct_length / on_true_length : 0.0;
  }
};

// `map` (0..100 percent, 255 unknown) decides which true faces were observed.
WallScore ScoreWalls(std::span<const mapping::Wall> walls, std::span<const TrueWall> truth,
                     const Grid2D<uint8_t>& map, const WallScoreOptions& options = {});

}  // namespace cartomatic::evaluation

#endif  // CARTOMATIC_ROBOT_EVALUATION_WALL_EVALUATION_H_
