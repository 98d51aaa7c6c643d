// Laser ranges as uint16 millimetres: how keyframe scans travel (DDS Keyframe)
// and how the station stores them (keyframe rows), so that a stored row holds
// exactly what the message carried. 0 marks an invalid reading.
#ifndef CARTOMATIC_SHARED_CORE_RANGE_ENCODING_H_
#define CARTOMATIC_SHARED_CORE_RANGE_ENCODING_H_

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace cartomatic {

inline constexpr uint16_t kInvalidRangeMm = 0;      // Not finite, or below range_min.
inline constexpr double kMaxEncodedRange = 65.535;  // Largest range uint16 millimetres hold (m).

// The reading in whole millimetres, rounded to the nearest: kInvalidRangeMm
// when it is not finite or below range_min; otherwise min(range, range_max,
// kMaxEncodedRange) (a no-return reading stays one), and at least 1 mm.
inline uint16_t EncodeRangeMm(double range, double range_min, double range_max) {
  if (!std::isfinite(range) || range < range_min) return kInvalidRangeMm;
  const double clamped = std::min({range, range_max, kMaxEncodedRange});
  return static_cast<uint16_t>(std::clamp(std::lround(clamped * 1000.0), 1L, 65535L));
}

// The reading of an encoded range (m), at most range_max; 0 (an invalid
// return for any range_min > 0) for kInvalidRangeMm. Division, not a product
// with 0.001f: the nearest float to the millimetre value, so that encoding it
// again gives the same count.
inline float DecodeRangeMm(uint16_t mm, float range_max) {
  if (mm == kInvalidRangeMm) return 0.0f;
  return std::min(static_cast<float>(mm) / 1000.0f, range_max);
}

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_RANGE_ENCODING_H_
