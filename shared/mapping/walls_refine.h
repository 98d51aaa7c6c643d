// The steps of ExtractWalls (walls.h) after the beam fit, kept apart from
// walls.cpp: the type of a wall from its beams, a wall split where its type
// changes along it, and collinear pieces joined (issue 15 §2, walls4).
//
// Type: the median range- and incidence-corrected remission of the beams
// (shared/core/remission.h) against the classes of shared/core/wall_types.h,
// and the glass signature (the share of beams that cross the face and end
// beyond it). Split: the same decision on 0.25 m bins along the wall, runs
// shorter than a minimum folded into their neighbours, and adjacent runs
// whose pooled evidence gives the same class merged again — a glass front in
// a brick corridor wall becomes a glass piece between two brick pieces.
// Join: two walls facing the same way on one line (each one's ends within a
// few centimetres of the other's line), apart by at most a gap whose cells
// behind the face are not free (the wall goes on: no door there) and whose
// cells in front are not occupied (no crossing wall), of the same type, are
// one wall; the joined line is the beam-weighted mean of the two (a
// staircase of cells on a SLAM map, a one-cell bump, noise: the
// split-and-merge's merge step, Nguyen et al., IROS 2005 §III-A).
//
// Docs: docs/walls.md "Extraction" steps 4, 7, 8. Pure, no I/O.
#ifndef CARTOMATIC_SHARED_MAPPING_WALLS_REFINE_H_
#define CARTOMATIC_SHARED_MAPPING_WALLS_REFINE_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"
#include "shared/mapping/walls.h"

namespace cartomatic::mapping::walls_internal {

// The beams that typed a wall, each at its position t along the wall's
// direction, measured from the wall's centre (m).
struct TypeEvidence {
  std::vector<Eigen::Vector2f> remissions;  // (t, corrected remission).
  std::vector<float> hits;                  // t of the beams on the face (cos >= min).
  std::vector<float> passes;                // t where beams crossed it and ended beyond.
};

// Sets w.type, w.remission, w.typed_beams and w.pass_fraction from the
// evidence within [t0, t1] (the glass signature on its inner 70 %); returns
// the decision's margin, 0..1 (0: unknown or on a class threshold).
double ClassifyWall(Wall& w, const TypeEvidence& e, double t0, double t1, const WallOptions& o);

// `w` (its line is centre + t * dir, t in [t0, t1]) cut where its type
// changes for at least options.min_type_run; one piece when it does not.
// Every piece classified by ClassifyWall on its own extent; its margin in
// `margins` (same order).
std::vector<Wall> SplitByType(const Wall& w, const Eigen::Vector2d& centre,
                              const Eigen::Vector2d& dir, double t0, double t1,
                              const TypeEvidence& e, const WallOptions& o,
                              std::vector<double>* margins);

// Joins collinear pieces in place (see the file comment); `cells` holds the
// beam ends' kinds (1: a surface, an obstacle whatever the map says; 2:
// range noise in front of a face, not an obstacle), indexed as
// map.limits().Index.
void JoinCollinear(std::vector<Wall>& walls, const Grid2D<uint8_t>& map,
                   const std::vector<uint8_t>& cells, const WallOptions& o);

// Of two walls facing the same way on one line and overlapping, the one with
// fewer beams goes (the same face seen twice).
void DropDuplicates(std::vector<Wall>& walls, const WallOptions& o);

// A short face with a longer face of the same facing 0.15-1.2 m behind it is
// furniture in front of a wall, not a wall: dropped.
void DropFurniture(std::vector<Wall>& walls, const WallOptions& o);

}  // namespace cartomatic::mapping::walls_internal

#endif  // CARTOMATIC_SHARED_MAPPING_WALLS_REFINE_H_
