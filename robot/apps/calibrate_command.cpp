// `cartomatic calibrate`: the LIDAR–Kinect calibration (robot/perception,
// paper §IV) offline on a simulated sequence — a scenario's world (file or
// defaults), one of its robots at its start pose, turning in place with the
// scenario's camera mount for that robot or a mis-mount from the flags —
// printing (and with --out writing) the result JSON with the estimate's error
// against the simulated truth. A refusal (no floor, no wall seen by both
// sensors, walls in one direction only) is printed as JSON with its reason
// and ends with a non-zero exit code.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>

#include "robot/apps/commands.h"
#include "robot/perception/calibration_json.h"
#include "robot/perception/kinect_calibration.h"
#include "robot/sim/calibration_sequence.h"
#include "robot/sim/scenario_3d.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/io/file_util.h"

namespace cartomatic::apps {
namespace {

struct CalibrateFlags {
  sim_dds::ScenarioOverrides scenario;
  int robot = 0;
  std::optional<double> roll_deg, pitch_deg, yaw_deg, dx_cm, dy_cm, dz_cm;
  int views = 12;
  std::optional<int> width, height;
  uint64_t seed = 1;
  std::string out;
};

int RunCalibrate(const CalibrateFlags& f) {
  Result<sim::Scenario> scenario = sim_dds::ScenarioWithOverrides(f.scenario);
  if (!scenario.ok()) return ReportError(scenario.status());
  if (f.robot < 0 || f.robot >= scenario->robots) {
    return ReportError(InvalidArgumentError("--robot " + std::to_string(f.robot) +
                                            ": the scenario has robots 0.." +
                                            std::to_string(scenario->robots - 1)));
  }
  Result<sim_dds::LoadedScenario> loaded = sim_dds::LoadScenarioWorld(*scenario);
  if (!loaded.ok()) return ReportError(loaded.status());
  const sim::World world(loaded->occupancy);
  std::optional<sim::Building> building;
  if (scenario->map_path.empty()) building = sim::GenerateBuilding(scenario->generated);
  Result<sim::World3D> world3d =
      sim::BuildWorld3D(world, scenario->world3d, building ? &*building : nullptr, scenario->seed);
  if (!world3d.ok()) return ReportError(world3d.status());

  // The mount: the scenario's for this robot, each flag replacing its part.
  sim::CameraMountSpec mount;
  if (static_cast<size_t>(f.robot) < scenario->rgbd.mounts.size()) {
    mount = scenario->rgbd.mounts[static_cast<size_t>(f.robot)];
  }
  if (f.roll_deg) mount.roll_deg = *f.roll_deg;
  if (f.pitch_deg) mount.pitch_deg = *f.pitch_deg;
  if (f.yaw_deg) mount.yaw_deg = *f.yaw_deg;
  if (f.dx_cm) mount.dx_cm = *f.dx_cm;
  if (f.dy_cm) mount.dy_cm = *f.dy_cm;
  if (f.dz_cm) mount.dz_cm = *f.dz_cm;
  const Eigen::Isometry3d truth = mount.CameraInRobot();

  sim::TurnInPlaceOptions sensors;
  sensors.views = f.views;
  sensors.kinect.width = f.width.value_or(scenario->rgbd.width);
  sensors.kinect.height = f.height.value_or(scenario->rgbd.height);
  sensors.kinect.noise = scenario->rgbd.noise;
  if (Status s = sensors.kinect.Validate(); !s.ok()) return ReportError(s);
  std::mt19937_64 rng(f.seed);
  const Pose2 start = loaded->starts[static_cast<size_t>(f.robot)];
  std::vector<perception::CalibrationView> views;
  for (sim::RgbdScanPair& p :
       sim::SimulateTurnInPlace(world, *world3d, start, truth, sensors, rng)) {
    views.push_back({std::move(p.frame), std::move(p.scan)});
  }
  perception::CalibrationOptions options;
  options.lidar_in_robot = sensors.lidar.mount;
  options.pixel_stride = std::max(1, 4 * sensors.kinect.width / 640);
  const Result<perception::CalibrationResult> r = perception::CalibrateKinect(views, options);

  nlohmann::json out = {
      {"source", loaded->source},
      {"robot", f.robot},
      {"start", {start.x(), start.y(), start.theta()}},
      {"views", f.views},
      {"resolution", {sensors.kinect.width, sensors.kinect.height}},
      {"true_camera_in_robot", perception::MountToJson(truth)},
  };
  if (r.ok()) {
    out["status"] = "ok";
    out["calibration"] = perception::CalibrationResultToJson(*r);
    const MountAngles a = MountAnglesOf(truth), e = MountAnglesOf(r->camera_in_robot);
    const Eigen::Vector3d dt = r->camera_in_robot.translation() - truth.translation();
    constexpr double kToDeg = 180.0 / std::numbers::pi;
    out["error"] = {{"x", dt.x()},
                    {"y", dt.y()},
                    {"z", dt.z()},
                    {"roll_deg", (e.roll - a.roll) * kToDeg},
                    {"pitch_deg", (e.pitch - a.pitch) * kToDeg},
                    {"yaw_deg", NormalizeAngle(e.yaw - a.yaw) * kToDeg}};
  } else {
    out["status"] = "refused";
    out["reason"] = r.status().message();
  }
  const std::string text = out.dump(2) + "\n";
  std::fputs(text.c_str(), stdout);
  if (!f.out.empty()) {
    if (Status s = io::WriteFileAtomically(f.out, text); !s.ok()) return ReportError(s);
  }
  return r.ok() ? 0 : ReportError(r.status());
}

}  // namespace

void AddCalibrateCommand(CLI::App& app, CommandRunner& runner) {
  auto flags = std::make_shared<CalibrateFlags>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "LIDAR-Kinect calibration (paper §IV) on a simulated turn in place: a scenario's robot "
      "with its (mis-)mount; prints the result JSON");
  cmd->add_option("--scenario", flags->scenario.scenario_file,
                  "Scenario file (JSON/YAML); none: the defaults (a generated building)");
  cmd->add_option("--generate-building", flags->scenario.generate_building,
                  "Rooms of a generated building instead of the scenario's map")
      ->check(CLI::Range(1, 200));
  cmd->add_option("--robot", flags->robot, "Which robot (its start pose and mount)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--roll-deg", flags->roll_deg, "Mis-mount roll (deg), replaces the scenario's");
  cmd->add_option("--pitch-deg", flags->pitch_deg, "Mis-mount pitch (deg)");
  cmd->add_option("--yaw-deg", flags->yaw_deg, "Mis-mount yaw (deg)");
  cmd->add_option("--dx-cm", flags->dx_cm, "Mis-mount x offset from nominal (cm)");
  cmd->add_option("--dy-cm", flags->dy_cm, "Mis-mount y offset from nominal (cm)");
  cmd->add_option("--dz-cm", flags->dz_cm, "Mis-mount z offset from nominal (cm)");
  cmd->add_option("--views", flags->views, "Headings over the full turn")
      ->check(CLI::Range(1, 360))
      ->capture_default_str();
  cmd->add_option("--width", flags->width, "Kinect width (px; default the scenario's rgbd)");
  cmd->add_option("--height", flags->height, "Kinect height (px)");
  cmd->add_option("--seed", flags->seed, "Sensor noise seed")->capture_default_str();
  cmd->add_option("--out", flags->out, "Also write the result JSON here");
  cmd->callback([flags, &runner] { runner.Set([flags] { return RunCalibrate(*flags); }); });
}

}  // namespace cartomatic::apps
