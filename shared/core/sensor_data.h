// Sensor data in core types: what the simulator produces, what log readers
// produce, and what SLAM consumes. Message structs (DDS) convert to these in
// one place (shared/dds); nothing above the sensor topics knows the source.
#ifndef CARTOMATIC_SHARED_CORE_SENSOR_DATA_H_
#define CARTOMATIC_SHARED_CORE_SENSOR_DATA_H_

#include <cstdint>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/time.h"

namespace cartomatic {

// A planar range scan in the sensor frame (x forward, angles counter-clockwise).
struct LaserScan {
  Time stamp;
  double angle_min = 0.0;        // Angle of beam 0 (rad).
  double angle_increment = 0.0;  // Between consecutive beams (rad).
  double range_min = 0.0;        // Returns below this are invalid (m).
  double range_max = 0.0;        // Returns at or beyond this mean "no return" (m).
  std::vector<float> ranges;     // Metres; >= range_max where there was no return.
  // Remission intensity per beam in the UTM-30LX's units (shared/core/
  // remission.h), one per range, or empty when the source has none; 0 where a
  // beam has no return.
  std::vector<float> intensities;

  double BeamAngle(size_t k) const { return angle_min + static_cast<double>(k) * angle_increment; }
  bool IsReturn(size_t k) const { return ranges[k] >= range_min && ranges[k] < range_max; }
  bool has_intensities() const { return !intensities.empty(); }
};

// Track encoder reading of a tracked differential-drive robot.
struct TrackOdometry {
  Time stamp;
  int64_t left_ticks = 0;   // Cumulative.
  int64_t right_ticks = 0;  // Cumulative.
  double left_speed = 0.0;  // m/s, measured over the last period.
  double right_speed = 0.0;
};

struct BatteryState {
  Time stamp;
  double voltage = 0.0;          // V.
  double state_of_charge = 1.0;  // 0..1.
  double current = 0.0;          // A, drawn.
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_SENSOR_DATA_H_
