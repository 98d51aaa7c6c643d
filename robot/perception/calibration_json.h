// The calibration's result as JSON (what `cartomatic calibrate` prints and
// the mission's summary.json carries per robot): angles in degrees, offsets in
// metres, each with its standard deviation and residual, the views used.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_CALIBRATION_JSON_H_
#define CARTOMATIC_ROBOT_PERCEPTION_CALIBRATION_JSON_H_

#include <nlohmann/json.hpp>

#include "robot/perception/kinect_calibration.h"

namespace cartomatic::perception {

// {"camera_in_robot": {"x":, "y":, "z":, "roll_deg":, "pitch_deg":, "yaw_deg":,
//   "matrix": [16 numbers, row-major 4 x 4]},
//  "parameters": {"x": {"value":, "stddev":, "residual_rms":, "observations":}, ...
//   (angles in degrees)}, "residual_rms_m":, "floor_rms_m":, "wall_rms_m":,
//  "line_rms_m":, "direction_ratio":, "walls_used":, "walls_rejected":,
//  "views": [{"view":, "floor":, "wall_planes":, "lidar_lines":, "walls_matched":,
//             "note":}, ...]}
nlohmann::json CalibrationResultToJson(const CalibrationResult& result);

// The mount as {"x":, "y":, "z":, "roll_deg":, "pitch_deg":, "yaw_deg":}.
nlohmann::json MountToJson(const Eigen::Isometry3d& camera_in_robot);

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_CALIBRATION_JSON_H_
