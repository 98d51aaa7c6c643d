// PLY (Stanford polygon format) export of coloured 3D point clouds, for
// viewers such as MeshLab and CloudCompare. Vertices only: x y z as float32,
// red green blue as uint8.
#ifndef CARTOMATIC_SHARED_IO_PLY_WRITER_H_
#define CARTOMATIC_SHARED_IO_PLY_WRITER_H_

#include <cstdint>
#include <span>
#include <string>

#include "shared/core/status.h"

namespace cartomatic::io {

struct ColoredPoint {
  float x = 0.0f;  // Metres.
  float y = 0.0f;
  float z = 0.0f;
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
};

enum class PlyFormat {
  kAscii,               // One "x y z r g b" line per point; exact (shortest round-trip floats).
  kBinaryLittleEndian,  // 15 bytes per point; the compact choice for large clouds.
};

// Writes `points` to `path` atomically. kInvalidArgument if a coordinate is
// not finite (PLY readers disagree on NaN), kNotFound if the folder does not
// exist, kUnavailable if writing fails.
Status WritePly(const std::string& path, std::span<const ColoredPoint> points, PlyFormat format);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_PLY_WRITER_H_
