// Colour as a wall-type cue where RGB-D is there (issue 15 §2: "colour where
// RGB-D is there"): the station's coloured 3D map (color_map3d.h, the robots'
// Kinect frames fused into voxels with a mean colour) is sampled on each
// extracted wall's face, and what the camera saw there revises the type the
// LIDAR's remission gave (walls.h step 4).
//
// Per wall, the voxel points within face_band of the face's plane (on the
// free side or just behind it), between min_height and max_height above the
// floor and within the wall's extent are the wall's colour sample: their
// count, the share of the wall's length bins (bin) holding any, the mean
// luma (Rec. 601 weights on 0..255 values, /255) and warmth ((r - b) / 255),
// and their ratio, the chroma: warmth / luma, which the shading (distance,
// incidence, exposure) scales out. The cue, from what the classes are
// (shared/core/wall_types.h):
//   - brick is bare fired clay: strongly red, chroma >= brick_min_chroma
//     (its red minus its blue is about its luma);
//   - plaster is paint: office paints are muted (pastels, whites, greys),
//     chroma below that (a salmon paint is about half of brick's);
//   - glass: the depth camera sees through a pane, so a glass face holds no
//     points of its own: a face that is covered (>= min_coverage of its bins)
//     is opaque.
// A wall whose sample is too thin (< min_points, or < min_coverage) keeps its
// LIDAR type. Otherwise the colour class replaces an "unknown" type, and
// replaces a LIDAR type it contradicts only when the LIDAR's decision was weak:
// a remission within ambiguous_remission of the plaster/brick boundary
// (WallOptions::plaster_min_remission), or a glass call on a covered face.
// A hand-set rule on two colour statistics and the see-through test, not a
// trained classifier; material recognition from appearance in general is
// e.g. Bell et al., "Material Recognition in the Wild with the Materials in
// Context Database", CVPR 2015. docs/walls.md "Colour" has the measurement.
//
// Pure: no I/O; deterministic.
#ifndef CARTOMATIC_SHARED_MAPPING_WALLS_COLOUR_H_
#define CARTOMATIC_SHARED_MAPPING_WALLS_COLOUR_H_

#include <span>

#include "shared/core/status.h"
#include "shared/mapping/color_map3d.h"
#include "shared/mapping/walls.h"

namespace cartomatic::mapping {

struct WallColourOptions {
  double face_band = 0.06;   // |distance to the face's plane| of a point on it (m).
  double min_height = 0.15;  // Heights used (m above the floor).
  double max_height = 2.3;
  double bin = 0.25;              // Length bins of the coverage (m).
  int min_points = 20;            // Fewer points on the face: no colour evidence.
  double min_coverage = 0.5;      // Share of the bins with points for the evidence.
  double brick_min_chroma = 0.6;  // warmth / luma of brick (measured: brick 0.63-0.78,
                                  // the reddest paint 0.40-0.44; docs/walls.md "Colour").
  // The LIDAR's plaster/brick call is weak within this of the boundary.
  double ambiguous_remission = 0.05;
  double plaster_min_remission = 0.55;  // As WallOptions::plaster_min_remission.

  // Positive sizes, heights ordered, shares in [0, 1]: kInvalidArgument
  // naming the field.
  Status Validate() const;
};

// What the camera saw on one wall's face.
struct WallColourSample {
  int points = 0;
  double coverage = 0.0;                // Share of the length bins with points.
  double luma = 0.0;                    // Mean, 0..1.
  double warmth = 0.0;                  // Mean (r - b) / 255.
  double chroma = 0.0;                  // warmth / luma.
  std::string colour_type = "unknown";  // "plaster", "brick" or "unknown" (too thin).
};

struct WallColourStats {
  int sampled = 0;  // Walls with colour evidence.
  int retyped = 0;  // Walls whose type the colour changed.
};

// The sample of one wall.
WallColourSample SampleWallColour(const Wall& wall, std::span<const ColorVoxelPoint> points,
                                  const WallColourOptions& options = {});

// Revises the walls' types with their colour samples (see above); the
// confidence of a retyped wall is the colour decision's (its coverage times
// its margin). kInvalidArgument when options do not Validate().
Result<WallColourStats> ApplyWallColour(std::span<Wall> walls,
                                        std::span<const ColorVoxelPoint> points,
                                        const WallColourOptions& options = {});

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_WALLS_COLOUR_H_
