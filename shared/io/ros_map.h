// ROS map_server floor plans: a YAML file describing an image (PGM, PNG, or
// anything OpenCV decodes) whose pixels are read as occupancy.
//
// Pixel rules follow map_server (ROS 1 image_loader.cpp; nav2_map_server for the
// scale/raw details): a pixel's shade is the mean of its colour channels scaled
// to [0, 1]; p = 1 - shade (p = shade if negate) is its occupancy probability.
//   trinary: p > occupied_thresh -> 100, p < free_thresh -> 0, else unknown.
//   scale:   as trinary, but in between -> round(100 (p - free) / (occ - free)),
//            and any pixel that is not fully opaque -> unknown.
//   raw:     the 8-bit shade (negated if negate) is the percent itself; values
//            above 100 -> unknown.
// Alpha only matters in scale mode, as in map_server. 16-bit images keep their
// precision (shade = value / 65535).
//
// Geometry: image row 0 is the TOP of the map (largest y), so core cell (i, j)
// is pixel (column i, row height - 1 - j). `origin` is the world pose of the
// lower-left corner of the lower-left pixel. A nonzero origin yaw is rejected:
// MapLimits grids are axis-aligned, and silently dropping the yaw (as many
// map_server consumers do) would misplace every wall.
#ifndef CARTOMATIC_SHARED_IO_ROS_MAP_H_
#define CARTOMATIC_SHARED_IO_ROS_MAP_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>

#include "shared/core/grid2d.h"
#include "shared/core/status.h"
#include "shared/io/file_util.h"

namespace cartomatic::io {

// Physical plausibility of a map (issue 18): a resolution of 1e300 or an
// origin of 1e15 parses but fails later in another process; refuse it here.
inline constexpr double kMinMapResolution = 1e-3;  // Metres per pixel (1 mm).
inline constexpr double kMaxMapResolution = 10.0;  // Metres per pixel.
inline constexpr double kMaxAbsMapOrigin = 1e6;    // Metres, for origin x and y.

struct RosMapMetadata {
  enum class Mode { kTrinary, kScale, kRaw };

  std::string image;                                 // As written (relative to the YAML's folder).
  double resolution = 0.05;                          // Metres per pixel, 1 mm to 10 m.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // Lower-left corner [x, y, yaw], yaw == 0.
  bool negate = false;                               // Black = free instead of black = occupied.
  double occupied_thresh = 0.65;                     // p above this is occupied.
  double free_thresh = 0.196;                        // p below this is free.
  Mode mode = Mode::kTrinary;                        // How in-between p values are read.
};

// Parses the YAML text of a map. Required: image, resolution, origin. Optional
// (map_server's usual values): negate (0), occupied_thresh (0.65), free_thresh
// (0.196), mode (trinary). Checks 0 <= free_thresh < occupied_thresh <= 1,
// kMinMapResolution <= resolution <= kMaxMapResolution, |origin x, y| <=
// kMaxAbsMapOrigin.
// Errors are kDataLoss (does not parse) or kInvalidArgument (parses, but a value
// is not allowed), with "source_name:line: field 'name': ..." in the message.
Result<RosMapMetadata> ParseRosMapYaml(std::string_view text, std::string_view source_name);

struct LoadOptions {
  int64_t max_cells = 100'000'000;  // Larger images are refused before decoding (kOutOfRange).
  // Decoded size (width x height x channels x bytes per channel, from the
  // header) above this is refused before decoding (kOutOfRange).
  int64_t max_decoded_bytes = int64_t{256} << 20;
  size_t max_image_file_bytes = kMaxImageFileBytes;  // Larger image files: kOutOfRange.
  size_t max_yaml_file_bytes = kMaxConfigFileBytes;  // Larger YAML files: kOutOfRange.
};

struct LoadedMap {
  RosMapMetadata metadata;
  std::string image_path;     // The image file actually read (resolved path).
  Grid2D<uint8_t> occupancy;  // 0..100 percent, kUnknownCell where unknown.
};

// Reads the YAML and its image (regular files only). The image size is read
// from the PGM/PNG header and checked against max_cells and max_decoded_bytes
// before any pixel is decoded; other formats are decoded first (OpenCV caps
// them at 2^30 pixels) and checked after.
// Errors: kNotFound (YAML or image missing), kDataLoss (does not parse or
// decode), kInvalidArgument (bad values, not a regular file), kOutOfRange (too
// many pixels or bytes).
Result<LoadedMap> LoadRosMap(const std::string& yaml_path, const LoadOptions& options = {});

struct WriteOptions {
  int free_max_percent = 25;      // Cells at or below this percent are written free (254).
  int occupied_min_percent = 65;  // Cells at or above this percent are written occupied (0).
};

// The two files of WriteRosMap, in memory (downloads). The YAML names
// `basename.pgm` as its image.
struct EncodedRosMap {
  std::string pgm;
  std::string yaml;
};
Result<EncodedRosMap> EncodeRosMap(const std::string& basename, const Grid2D<uint8_t>& occupancy,
                                   const WriteOptions& options = {});

// The PNG of WritePng, in memory.
Result<std::string> EncodePng(const Grid2D<uint8_t>& occupancy, const WriteOptions& options = {});

// Writes `dir/basename.pgm` (binary P5, like map_saver: 0 = occupied,
// 254 = free, 205 = unknown or in between) and `dir/basename.yaml` (trinary,
// occupied_thresh 0.65, free_thresh 0.196, negate 0, origin of the grid), each
// atomically. LoadRosMap of the result gives back the same limits and the same
// free / occupied / unknown classification.
// REQUIRES: 0 <= free_max_percent < occupied_min_percent <= 100.
// Errors: kInvalidArgument (empty grid), kNotFound (no such dir), kUnavailable.
Status WriteRosMap(const std::string& dir, const std::string& basename,
                   const Grid2D<uint8_t>& occupancy, const WriteOptions& options = {});

// The same gray levels as WriteRosMap, as an 8-bit gray PNG (row 0 = top).
Status WritePng(const std::string& path, const Grid2D<uint8_t>& occupancy,
                const WriteOptions& options = {});

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_ROS_MAP_H_
