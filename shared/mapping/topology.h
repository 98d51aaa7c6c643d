// The topological map of a floor (issue 15 §3; paper §I: "a topological map
// of the building"): rooms and corridors segmented from a 2D occupancy map,
// the doors between them (position, width, the two spaces they join) and the
// graph of spaces and doors.
//
// Segmentation follows the family of ipa_room_segmentation (Bormann, Jordan,
// Li, Hampp & Hägele, "Room Segmentation: Survey, Implementation, and
// Analysis", ICRA 2016), written here from the paper's description:
//  - kDistance, "distance transform segmentation" (§III-B): the free space is
//    thresholded on its Euclidean distance to the walls at every radius of a
//    range; the radius that leaves the most separate cores of at least
//    min_core_area is kept, and its cores are the room seeds.
//  - kMorphological, "morphological segmentation" (§III-A): the free space is
//    eroded one cell at a time (as a threshold on the exact distance map); a
//    component that comes off with a core area in [min_core_area,
//    max_core_area] becomes a seed and leaves the map; erosion goes on until
//    nothing is left.
// Both then grow the seeds back over the free cells by a breadth-first
// wavefront (every seed at the same speed), so two spaces meet in the middle
// of the narrow passage that separated their cores. Each connected piece of
// the boundary between two spaces is a door if it is at most max_door_width
// long, otherwise the two spaces were cut where there is no door (a corridor
// narrowing, a wide opening) and are merged. Spaces smaller than
// min_space_area (nooks, slivers at a frontier) join the neighbour they share
// the most boundary with. A space is a corridor when it is long and narrow:
// area / (2 x inscribed radius)² >= corridor_elongation.
//
// Partial maps: unknown cells are never free — no seed, no growth and no
// area there — but only walls narrow the free space (the distance is to
// obstacle cells, not to the unknown), so a frontier makes neither a door nor
// a room. Incremental: UpdateTopology reuses the previous result when no
// cell's class changed, and the kDistance radius of the previous result
// instead of scanning them all (docs/topology.md gives the costs).
//
// Pure, no I/O. docs/topology.md explains the method and its scores.
#ifndef CARTOMATIC_SHARED_MAPPING_TOPOLOGY_H_
#define CARTOMATIC_SHARED_MAPPING_TOPOLOGY_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/status.h"

namespace cartomatic::mapping {

enum class SegmentationMethod : uint8_t { kDistance, kMorphological };
enum class SpaceKind : uint8_t { kRoom, kCorridor };

// "distance", "morphological"; "room", "corridor".
const char* SegmentationMethodName(SegmentationMethod method);
const char* SpaceKindName(SpaceKind kind);

struct TopologyOptions {
  SegmentationMethod method = SegmentationMethod::kDistance;
  // Wire-encoded map cells (0..100 percent, kUnknownCell = 255): occupied at
  // this percentage or more, free below.
  int occupied_percent = 50;
  // kDistance: the radii scanned (m), from min to max by radius_step.
  double min_radius = 0.35;
  double max_radius = 1.5;
  double radius_step = 0.05;
  // A core (the cells beyond the radius) smaller than this is noise (m²).
  double min_core_area = 0.5;
  // kMorphological: a component comes off as a room when its core is at most
  // this large (m²); larger ones erode further.
  double max_core_area = 60.0;
  // A boundary piece between two spaces at most this long is a door (m);
  // longer ones merge the two spaces.
  double max_door_width = 1.6;
  // Narrower boundary pieces are noise, not doors (m): they still join the
  // two spaces' graph only if there is no other door between them.
  double min_door_width = 0.4;
  // A door's position and width from the shortest chord between its two
  // jambs (walls at both ends, unknown cells allowed on the way) where there
  // is one; false: from the boundary between the two spaces only (the
  // free cells' meeting line, which on a partial map may cover only the part
  // of the opening a robot saw through).
  bool door_from_jambs = true;
  // With door_from_jambs, a piece no jamb-to-jamb chord crosses looks for the
  // opening among the free cells near it (the two spaces' fronts can meet off
  // the opening on a partial map); false: it keeps the boundary's estimate.
  bool door_chord_near_boundary = true;
  // Spaces smaller than this join their main neighbour (m²).
  double min_space_area = 1.5;
  // Long and narrow spaces are corridors: area / (2 r_in)² at least this.
  double corridor_elongation = 4.0;
  // Polygon simplification tolerance (m, Douglas–Peucker).
  double polygon_tolerance = 0.05;
};

// Returns kInvalidArgument naming the first option out of range.
Status ValidateTopologyOptions(const TopologyOptions& options);

struct Space {
  int id = 0;
  SpaceKind kind = SpaceKind::kRoom;
  std::vector<Eigen::Vector2d> polygon;  // Outer outline, world (m), counter-clockwise.
  double area_m2 = 0.0;                  // Free cells x resolution².
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double inscribed_radius = 0.0;  // Largest distance to a wall inside it (m).
  std::string label;              // "room 3", "corridor 1".
  std::vector<int> doors;         // Ids of the doors on its boundary.
};

struct Door {
  int id = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // Middle of the opening (m).
  // Direction of passage (rad, mission frame): from spaces[0] to spaces[1],
  // across the opening.
  double yaw = 0.0;
  double width_m = 0.0;                // Length of the opening (m).
  std::array<int, 2> spaces = {0, 0};  // The two space ids it joins, lower first.
};

struct TopologyEdge {
  int from = 0;  // Space id.
  int to = 0;    // Space id.
  int door = 0;  // Door id.
};

struct Topology {
  std::vector<Space> spaces;
  std::vector<Door> doors;
  std::vector<TopologyEdge> edges;  // One per door.
  // Space id of every cell, -1 where no space (walls, unknown, outside).
  Grid2D<int32_t> labels;
  // What UpdateTopology needs to tell what changed.
  Grid2D<uint8_t> cell_classes;  // 0 unknown, 1 free, 2 occupied.
  double radius = 0.0;           // kDistance: the radius kept (m).
  int cores = 0;                 // Seeds the segmentation started from.
};

// Segments `occupancy` (wire encoding, see TopologyOptions::occupied_percent).
// Deterministic: spaces in scan order of their first cell, doors in order of
// their space pair then position.
// Returns kInvalidArgument on bad options or an empty map.
Result<Topology> ComputeTopology(const Grid2D<uint8_t>& occupancy,
                                 const TopologyOptions& options = {});

// Same as ComputeTopology on `occupancy`, reusing `previous` (computed with
// the same options): unchanged cell classes return it as it is; otherwise a
// kDistance update tries the previous radius first and scans the range only
// if the seeds it gives are fewer than before.
Result<Topology> UpdateTopology(const Topology& previous, const Grid2D<uint8_t>& occupancy,
                                const TopologyOptions& options = {});

// True if every door joins two existing, different spaces and the graph of
// spaces is connected; `why` says what is wrong otherwise.
bool TopologyIsConsistent(const Topology& topology, std::string* why);

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_TOPOLOGY_H_
