// How much two robots' maps disagree (issue 5 §3): robots map in one mission
// frame fixed by their known start poses, without map alignment, so drift of
// one robot's SLAM shows up as walls that do not coincide with the other's.
#ifndef CARTOMATIC_ROBOT_EVALUATION_MAP_AGREEMENT_H_
#define CARTOMATIC_ROBOT_EVALUATION_MAP_AGREEMENT_H_

#include <cstdint>

#include "shared/core/grid2d.h"

namespace cartomatic::evaluation {

struct MapAgreementOptions {
  int occupied_percent = 65;     // Wire occupancy >= this is an obstacle.
  double wall_tolerance = 0.10;  // An obstacle of a matches one of b within this (m).
};

struct MapAgreement {
  int64_t both_known = 0;     // Cells of a whose centre b also knows.
  int64_t conflicting = 0;    // ...where one says obstacle and the other free.
  int64_t a_walls = 0;        // Obstacle cells of a inside b's known area.
  int64_t matched_walls = 0;  // ...with an obstacle of b within wall_tolerance.
  double conflict_fraction() const {
    return both_known > 0 ? double(conflicting) / double(both_known) : 0.0;
  }
  double wall_match() const { return a_walls > 0 ? double(matched_walls) / double(a_walls) : 1.0; }
};

// Compares a against b cell by cell through world coordinates (any origins and
// resolutions). Not symmetric: wall_match is for a's walls.
MapAgreement CompareMaps(const Grid2D<uint8_t>& a, const Grid2D<uint8_t>& b,
                         const MapAgreementOptions& options = {});

}  // namespace cartomatic::evaluation

#endif  // CARTOMATIC_ROBOT_EVALUATION_MAP_AGREEMENT_H_
