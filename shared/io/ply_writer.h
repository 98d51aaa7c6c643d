// PLY (Stanford polygon format) export of coloured 3D point clouds, for
// viewers such as MeshLab, CloudCompare and three.js's PLYLoader. Vertices
// only: x y z as float32, red green blue as uint8. The reader takes back what
// the writer writes (tests, tools), not every PLY.
#ifndef CARTOMATIC_SHARED_IO_PLY_WRITER_H_
#define CARTOMATIC_SHARED_IO_PLY_WRITER_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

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

// The file's bytes in memory (an HTTP download). kInvalidArgument as WritePly.
Result<std::string> EncodePly(std::span<const ColoredPoint> points, PlyFormat format);

// Parses a vertex-only PLY with exactly the properties WritePly writes
// (float x y z, uchar red green blue), ascii or binary_little_endian;
// comment lines are skipped. kDataLoss naming what is wrong otherwise: not a
// PLY, another layout, a count that the body does not hold.
Result<std::vector<ColoredPoint>> ParsePly(const std::string& bytes);
// ParsePly of a file; kNotFound if it cannot be read.
Result<std::vector<ColoredPoint>> ReadPly(const std::string& path);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_PLY_WRITER_H_
