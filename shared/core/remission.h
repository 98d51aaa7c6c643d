// LIDAR remission (issue 15 §1): the intensity model a beam's return follows,
// its inverse (the surface's remission from a measured intensity) and the
// compact uint8 code keyframes carry intensities in.
//
// Model. A planar time-of-flight LIDAR receives from a diffuse (Lambertian)
// surface a power proportional to remission × cos(incidence) / range², the
// radar/LIDAR equation for an extended target (Jelalian, "Laser Radar
// Systems", 1992, §1; the range and incidence correction of Kashani et al.,
// "A Review of LIDAR Radiometric Processing", Sensors 15, 2015, eq. 6 and
// §4). The Hokuyo UTM-30LX reports that as an unsigned "intensity" (SCIP 2.0
// ME command) whose raw values reach a few thousand at a few metres on white
// paper and saturate close to the sensor; `gain` puts the model in those
// units and `saturation` clips it. docs/walls.md "Remission model".
#ifndef CARTOMATIC_SHARED_CORE_REMISSION_H_
#define CARTOMATIC_SHARED_CORE_REMISSION_H_

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace cartomatic {

struct RemissionModel {
  // Intensity of a remission-1 surface at 1 m, beam on the normal (units·m²).
  double gain = 4000.0;
  double saturation = 12000.0;  // Largest intensity the receiver reports.
  double min_cos = 0.05;        // Incidence cosines below this count as this (grazing beams).

  // Noise-free intensity of a return from a surface of `remission` (0..1) at
  // `range` (m) with the beam at `cos_incidence` to its normal.
  double Intensity(double remission, double range, double cos_incidence) const {
    const double r = std::max(range, 1e-3);
    const double c = std::clamp(cos_incidence, min_cos, 1.0);
    return std::min(saturation, gain * remission * c / (r * r));
  }
  // The surface's remission from a measured intensity, corrected for range
  // and incidence (the inverse of Intensity below saturation).
  double Remission(double intensity, double range, double cos_incidence) const {
    const double c = std::clamp(cos_incidence, min_cos, 1.0);
    return intensity * range * range / (gain * c);
  }
  bool Saturated(double intensity) const { return intensity >= 0.99 * saturation; }
};

// Intensities as uint8 on a logarithmic scale from 1 to kMaxEncodedIntensity
// (a step of 3.8 %, ±1.9 % quantisation error): how keyframes carry them on
// the wire, in the robot's journal and in the station's store. 0 = no
// intensity (no return, or below 1).
inline constexpr uint8_t kNoIntensity = 0;
inline constexpr double kMaxEncodedIntensity = 16000.0;

inline uint8_t EncodeIntensity(double intensity) {
  if (!std::isfinite(intensity) || intensity < 1.0) return kNoIntensity;
  const double x =
      std::log(std::min(intensity, kMaxEncodedIntensity)) / std::log(kMaxEncodedIntensity) * 254.0;
  return static_cast<uint8_t>(std::clamp(std::lround(x) + 1L, 1L, 255L));
}

inline float DecodeIntensity(uint8_t code) {
  if (code == kNoIntensity) return 0.0f;
  return static_cast<float>(
      std::exp(static_cast<double>(code - 1) / 254.0 * std::log(kMaxEncodedIntensity)));
}

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_REMISSION_H_
