#include "robot/perception/calibration_json.h"

#include <numbers>

namespace cartomatic::perception {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

nlohmann::json ParameterToJson(const ParameterEstimate& p, double scale) {
  return {{"value", p.value * scale},
          {"stddev", p.stddev * scale},
          {"residual_rms", p.residual_rms * scale},
          {"observations", p.observations}};
}

}  // namespace

nlohmann::json MountToJson(const Eigen::Isometry3d& camera_in_robot) {
  const MountAngles a = MountAnglesOf(camera_in_robot);
  const Eigen::Vector3d t = camera_in_robot.translation();
  return {{"x", t.x()},
          {"y", t.y()},
          {"z", t.z()},
          {"roll_deg", a.roll * kRadToDeg},
          {"pitch_deg", a.pitch * kRadToDeg},
          {"yaw_deg", a.yaw * kRadToDeg}};
}

nlohmann::json CalibrationResultToJson(const CalibrationResult& r) {
  nlohmann::json mount = MountToJson(r.camera_in_robot);
  nlohmann::json matrix = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) matrix.push_back(r.camera_in_robot.matrix()(i, j));
  }
  mount["matrix"] = matrix;
  nlohmann::json views = nlohmann::json::array();
  for (const CalibrationViewUse& v : r.views) {
    views.push_back({{"view", v.view},
                     {"floor", v.floor},
                     {"wall_planes", v.wall_planes},
                     {"lidar_lines", v.lidar_lines},
                     {"walls_matched", v.walls_matched},
                     {"note", v.note}});
  }
  return {{"camera_in_robot", mount},
          {"parameters",
           {{"x", ParameterToJson(r.x, 1.0)},
            {"y", ParameterToJson(r.y, 1.0)},
            {"z", ParameterToJson(r.z, 1.0)},
            {"roll_deg", ParameterToJson(r.roll, kRadToDeg)},
            {"pitch_deg", ParameterToJson(r.pitch, kRadToDeg)},
            {"yaw_deg", ParameterToJson(r.yaw, kRadToDeg)}}},
          {"residual_rms_m", r.residual_rms},
          {"floor_rms_m", r.floor_rms},
          {"wall_rms_m", r.wall_rms},
          {"line_rms_m", r.line_rms},
          {"direction_ratio", r.direction_ratio},
          {"walls_used", r.walls_used},
          {"walls_rejected", r.walls_rejected},
          {"views", views}};
}

}  // namespace cartomatic::perception
