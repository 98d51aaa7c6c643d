#include "robot/sim/sensors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "robot/sim/geometry.h"
#include "shared/core/status.h"

namespace cartomatic::sim {
namespace {

constexpr double kGravity = 9.81;

// Distance to the nearest of the other bodies along a ray, or `limit`.
double NearestBody(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                   std::span<const Pose2> bodies, double side, double limit) {
  double best = limit;
  for (const Pose2& body : bodies) {
    if (const auto t = RaySquareDistance(origin, direction, body, side)) best = std::min(best, *t);
  }
  return best;
}

// What a beam's return came from: the remission and the incidence cosine.
struct BeamSurface {
  double remission = 0.0;
  double cos_incidence = 1.0;
};

// The object section's outward normal at boundary point p.
Eigen::Vector2d SectionNormal(const ObjectSection& s, const Eigen::Vector2d& p) {
  if (s.circle) return (p - s.centre).normalized();
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  const Eigen::Vector2d d = p - s.centre;
  const Eigen::Vector2d local(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y());
  const bool x_side = std::abs(local.x()) / s.half.x() > std::abs(local.y()) / s.half.y();
  const Eigen::Vector2d n_local = x_side ? Eigen::Vector2d(local.x() > 0 ? 1.0 : -1.0, 0.0)
                                         : Eigen::Vector2d(0.0, local.y() > 0 ? 1.0 : -1.0);
  return Eigen::Vector2d(c * n_local.x() - sn * n_local.y(), sn * n_local.x() + c * n_local.y());
}

// The wall surface a beam ending at `range` met: the cell it entered and the
// cell face it crossed (axis-aligned), the face's material from the 3D world
// when there is one.
BeamSurface WallSurface(const World& world, const World3D* world3d, const Eigen::Vector2d& origin,
                        const Eigen::Vector2d& dir, double range, const LidarOptions& options) {
  const MapLimits& lim = world.limits();
  const Eigen::Vector2d p = origin + range * dir;
  const CellIndex wall = lim.WorldToCell(p + 1e-4 * dir);
  const CellIndex before = lim.WorldToCell(p - 1e-4 * dir);
  // The face crossed: the axis along which the cell changed (the nearer cell
  // border of the hit point when both did, a corner).
  bool x_face = wall.x() != before.x();
  if (wall.x() != before.x() && wall.y() != before.y()) {
    const Eigen::Vector2d local = (p - lim.origin()) / lim.resolution();
    const double fx = std::abs(local.x() - std::round(local.x()));
    const double fy = std::abs(local.y() - std::round(local.y()));
    x_face = fx < fy;
  }
  BeamSurface s;
  s.cos_incidence = std::abs(x_face ? dir.x() : dir.y());
  s.remission = options.default_remission;
  if (world3d != nullptr) {
    const CellIndex free_side =
        x_face ? CellIndex(before.x(), wall.y()) : CellIndex(wall.x(), before.y());
    s.remission = world3d->materials()[world3d->FaceMaterial(wall, free_side)].remission;
  }
  return s;
}

// Glass panes and objects of the 3D world on the ranges of a scan; `object`
// gets, per beam, the index into `sections` of the object it ends on, or -1.
void SeeWorld3D(const World3D& world3d, const Eigen::Vector2d& origin, double start,
                const LidarOptions& options, std::mt19937_64& rng, std::span<float> ranges,
                const std::vector<ObjectSection>& sections, std::span<int> object) {
  const auto direction = [&](size_t k) {
    const double a = start + static_cast<double>(k) * options.angle_increment;
    return Eigen::Vector2d(std::cos(a), std::sin(a));
  };
  if (world3d.has_glass() && options.glass_pass_probability > 0.0) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const MapLimits& limits = world3d.limits();
    for (size_t k = 0; k < ranges.size(); ++k) {
      if (ranges[k] >= options.range_max) continue;
      const Eigen::Vector2d dir = direction(k);
      // Just inside the cell the beam entered (cells are >= 1 cm).
      const CellIndex cell = limits.WorldToCell(origin + (ranges[k] + 1e-4) * dir);
      if (!world3d.IsGlass(cell) || unit(rng) >= options.glass_pass_probability) continue;
      const double a = start + static_cast<double>(k) * options.angle_increment;
      ranges[k] =
          static_cast<float>(world3d.opaque_walls().Cast(origin, a, options.range_max).range);
    }
  }
  const int n = static_cast<int>(ranges.size());
  const int full_turn =
      static_cast<int>(std::lround(2.0 * std::numbers::pi / options.angle_increment));
  for (size_t si = 0; si < sections.size(); ++si) {
    const ObjectSection& s = sections[si];
    const Eigen::Vector2d m = s.centre - origin;
    const double d = m.norm();
    if (d - s.radius >= options.range_max) continue;
    // Beams within the section's angular extent, one beam of margin.
    const double half = d > s.radius ? std::asin(s.radius / d) : std::numbers::pi;
    double rel = std::atan2(m.y(), m.x()) - start;
    rel -= 2.0 * std::numbers::pi * std::floor(rel / (2.0 * std::numbers::pi));
    const int k0 = static_cast<int>(std::floor((rel - half) / options.angle_increment)) - 1;
    const int k1 = static_cast<int>(std::ceil((rel + half) / options.angle_increment)) + 1;
    for (int k = k0; k <= k1; ++k) {
      for (const int kk : {k, k - full_turn, k + full_turn}) {
        if (kk < 0 || kk >= n) continue;
        const auto t = RaySectionDistance(origin, direction(static_cast<size_t>(kk)), s);
        if (t && *t < ranges[kk]) {
          ranges[kk] = static_cast<float>(*t);
          object[kk] = static_cast<int>(si);
        }
      }
    }
  }
}

}  // namespace

LaserScan SimulateLaserScan(const World& world, const Pose2& sensor_pose,
                            std::span<const Pose2> other_bodies, double body_side,
                            const LidarOptions& options, std::mt19937_64& rng, Time stamp,
                            const World3D* world3d) {
  CARTO_CHECK(options.num_beams > 0 && options.range_max > options.range_min);
  LaserScan scan;
  scan.stamp = stamp;
  scan.angle_min = options.angle_min;
  scan.angle_increment = options.angle_increment;
  scan.range_min = options.range_min;
  scan.range_max = options.range_max;
  scan.ranges.resize(static_cast<size_t>(options.num_beams));
  const Eigen::Vector2d origin = sensor_pose.translation();
  const double start = sensor_pose.theta() + options.angle_min;
  world.ray_caster().CastScan(origin, start, options.angle_increment, options.range_max,
                              scan.ranges);

  const size_t n = scan.ranges.size();
  std::vector<ObjectSection> sections;
  std::vector<int> object(n, -1);
  if (world3d != nullptr) {
    sections = world3d->SectionsAt(options.height);
    SeeWorld3D(*world3d, origin, start, options, rng, scan.ranges, sections, object);
  }
  // The surface of every beam (before the bodies, which may come nearer).
  std::vector<BeamSurface> surface;
  if (options.intensities) {
    surface.resize(n);
    for (size_t k = 0; k < n; ++k) {
      if (scan.ranges[k] >= options.range_max) continue;
      const double a = start + static_cast<double>(k) * options.angle_increment;
      const Eigen::Vector2d dir(std::cos(a), std::sin(a));
      if (object[k] >= 0) {
        const ObjectSection& sec = sections[static_cast<size_t>(object[k])];
        const Eigen::Vector2d normal = SectionNormal(sec, origin + scan.ranges[k] * dir);
        surface[k].cos_incidence = std::abs(normal.dot(dir));
        surface[k].remission = sec.remission;
      } else {
        surface[k] = WallSurface(world, world3d, origin, dir, scan.ranges[k], options);
      }
    }
  }

  // The other robots' bodies: min over all of them, each only on the beams
  // within its circumscribed circle's angular extent (one beam of margin;
  // RaySquareDistance misses every other beam), so that a scan costs a few
  // dozen body tests rather than bodies x beams (issue 17, speed).
  std::vector<double> body_range;
  const int beams = static_cast<int>(n);
  const int full_turn =
      static_cast<int>(std::lround(2.0 * std::numbers::pi / options.angle_increment));
  const double body_radius = CircumscribedRadius(body_side);
  for (const Pose2& body : other_bodies) {
    const Eigen::Vector2d m = body.translation() - origin;
    const double d = m.norm();
    if (d >= options.range_max + body_side) continue;
    if (body_range.empty()) body_range.assign(scan.ranges.begin(), scan.ranges.end());
    const auto test = [&](int k) {
      const double a = start + static_cast<double>(k) * options.angle_increment;
      if (const auto t = RaySquareDistance(origin, Eigen::Vector2d(std::cos(a), std::sin(a)), body,
                                           body_side)) {
        body_range[static_cast<size_t>(k)] = std::min(body_range[static_cast<size_t>(k)], *t);
      }
    };
    if (d <= body_radius || full_turn <= 0) {
      for (int k = 0; k < beams; ++k) test(k);
      continue;
    }
    const double half = std::asin(body_radius / d);
    double rel = std::atan2(m.y(), m.x()) - start;
    rel -= 2.0 * std::numbers::pi * std::floor(rel / (2.0 * std::numbers::pi));
    const int k0 = static_cast<int>(std::floor((rel - half) / options.angle_increment)) - 1;
    const int k1 = static_cast<int>(std::ceil((rel + half) / options.angle_increment)) + 1;
    // The window is under half a turn wide (d > radius): no beam comes twice.
    for (int k = k0; k <= k1; ++k) {
      for (const int kk : {k, k - full_turn, k + full_turn}) {
        if (kk >= 0 && kk < beams) test(kk);
      }
    }
  }
  // Largest real return: a reading just under range_max stays a return.
  const float max_return = std::nextafter(static_cast<float>(options.range_max), 0.0f);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<double> true_ranges(options.intensities ? n : 0);
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    double range = scan.ranges[k];
    if (!body_range.empty()) {
      range = body_range[k];
      if (options.intensities && range < scan.ranges[k]) {
        surface[k] = BeamSurface{options.body_remission, 0.8};  // A body side at ~37°.
      }
    }
    if (options.intensities) true_ranges[k] = range;
    // One normal per beam whatever the outcome keeps the random stream aligned.
    const double noise =
        unit(rng) * (range < options.near_limit ? options.near_sigma : options.far_sigma);
    if (range >= options.range_max) {
      scan.ranges[k] = static_cast<float>(options.range_max);
      continue;
    }
    const double measured = range + noise;
    if (measured < options.range_min) {
      scan.ranges[k] = 0.0f;
    } else {
      scan.ranges[k] = std::min(static_cast<float>(measured), max_return);
    }
  }
  if (options.intensities) {
    // A generator of its own: the range stream above is what it is without
    // intensities.
    const uint64_t seed =
        static_cast<uint64_t>(stamp.time_since_epoch().count()) * 0x9e3779b97f4a7c15ULL ^
        static_cast<uint64_t>(std::llround(origin.x() * 1e4)) * 0xbf58476d1ce4e5b9ULL ^
        static_cast<uint64_t>(std::llround(origin.y() * 1e4));
    std::mt19937_64 irng(seed);
    scan.intensities.assign(n, 0.0f);
    for (size_t k = 0; k < n; ++k) {
      if (!scan.IsReturn(k)) continue;
      const double clean = options.remission.Intensity(surface[k].remission, true_ranges[k],
                                                       surface[k].cos_incidence);
      const double noisy = clean * (1.0 + options.intensity_sigma_rel * unit(irng)) +
                           options.intensity_sigma_abs * unit(irng);
      scan.intensities[k] =
          static_cast<float>(std::clamp(noisy, 0.0, options.remission.saturation));
    }
  }
  return scan;
}

TrackOdometry TrackEncoders::Read(double left_travel, double right_travel, Time stamp) {
  const double k = options_.ticks_per_metre();
  TrackOdometry odom;
  odom.stamp = stamp;
  odom.left_ticks = static_cast<int64_t>(std::floor(left_travel * k));
  odom.right_ticks = static_cast<int64_t>(std::floor(right_travel * k));
  if (has_previous_) {
    CARTO_CHECK(stamp > previous_.stamp);
    const double dt = ToSeconds(stamp - previous_.stamp);
    odom.left_speed = static_cast<double>(odom.left_ticks - previous_.left_ticks) / k / dt;
    odom.right_speed = static_cast<double>(odom.right_ticks - previous_.right_ticks) / k / dt;
  }
  previous_ = odom;
  has_previous_ = true;
  return odom;
}

double MotorPower(const TrackSpeeds& speeds, const TrackSpeeds& acceleration,
                  const MiniRexOptions& body, const BatteryOptions& options) {
  // Each track carries half the weight and accelerates half the mass.
  const double half_mass = 0.5 * options.robot_mass;
  double mechanical = 0.0;
  for (const auto& [v, a] : std::array{std::pair{speeds.left, acceleration.left},
                                       std::pair{speeds.right, acceleration.right}}) {
    const double force = half_mass * (kGravity * options.rolling_resistance * (v > 0 ? 1 : -1) + a);
    mechanical += std::max(0.0, force * v);
  }
  // Skid-steering: the tracks scrape sideways; the resisting moment of a
  // uniformly loaded contact patch is mu * m * g * L / 4.
  const double yaw_rate = std::abs(TrackKinematics(speeds, body).angular);
  const double moment =
      options.turning_resistance * options.robot_mass * kGravity * options.track_contact_length / 4;
  mechanical += moment * yaw_rate;
  return mechanical / options.drivetrain_efficiency;
}

double LiPoCellVoltage(double soc) {
  // Typical Li-Po discharge curve at low C rate, every 10% of charge.
  static constexpr std::array<double, 11> kVolts = {3.30, 3.68, 3.73, 3.77, 3.80, 3.84,
                                                    3.87, 3.93, 4.00, 4.08, 4.20};
  const double x = std::clamp(soc, 0.0, 1.0) * 10.0;
  const int i = std::min(9, static_cast<int>(x));
  return kVolts[i] + (x - i) * (kVolts[i + 1] - kVolts[i]);
}

Battery::Battery(const BatteryOptions& options)
    : options_(options), state_of_charge_(options.initial_state_of_charge) {
  CARTO_CHECK(options.capacity_ah > 0.0 && options.usable_fraction > 0.0);
  CARTO_CHECK(options.series_cells > 0);
}

void Battery::Discharge(double motor_power, Duration dt) {
  const double power = options_.electronics_power + std::max(0.0, motor_power);
  const double open_circuit = options_.series_cells * LiPoCellVoltage(state_of_charge_);
  const double r = options_.internal_resistance;
  // P = (Voc - I R) I, the smaller root.
  const double disc = std::max(0.0, open_circuit * open_circuit - 4.0 * r * power);
  current_ = r > 0.0 ? (open_circuit - std::sqrt(disc)) / (2.0 * r) : power / open_circuit;
  const double hours = ToSeconds(dt) / 3600.0;
  state_of_charge_ = std::max(
      0.0, state_of_charge_ - current_ * hours / (options_.capacity_ah * options_.usable_fraction));
}

double Battery::voltage() const {
  return options_.series_cells * LiPoCellVoltage(state_of_charge_) -
         current_ * options_.internal_resistance;
}

BatteryState Battery::Read(Time stamp, std::mt19937_64& rng) const {
  std::normal_distribution<double> noise(0.0, options_.voltage_noise);
  BatteryState state;
  state.stamp = stamp;
  state.voltage = voltage() + noise(rng);
  state.state_of_charge = state_of_charge_;
  state.current = current_;
  return state;
}

SonarReading SimulateSonar(const World& world, const Pose2& robot_pose,
                           std::span<const Pose2> other_bodies, double body_side,
                           const SonarOptions& options, std::mt19937_64& rng, Time stamp) {
  CARTO_CHECK(options.rays_per_cone >= 1);
  SonarReading reading;
  reading.stamp = stamp;
  reading.range_min = options.range_min;
  reading.range_max = options.range_max;
  std::normal_distribution<double> noise(0.0, options.sigma);
  for (const Pose2& mount : options.mounts) {
    const Pose2 sensor = robot_pose * mount;
    double nearest = options.range_max;
    for (int k = 0; k < options.rays_per_cone; ++k) {
      const double offset =
          options.rays_per_cone == 1
              ? 0.0
              : options.cone_angle * (static_cast<double>(k) / (options.rays_per_cone - 1) - 0.5);
      const double a = sensor.theta() + offset;
      double r = world.ray_caster().Cast(sensor.translation(), a, options.range_max).range;
      r = NearestBody(sensor.translation(), Eigen::Vector2d(std::cos(a), std::sin(a)), other_bodies,
                      body_side, r);
      nearest = std::min(nearest, r);
    }
    const double n = noise(rng);
    const double measured = nearest >= options.range_max
                                ? options.range_max
                                : std::clamp(nearest + n, options.range_min, options.range_max);
    reading.ranges.push_back(static_cast<float>(measured));
  }
  return reading;
}

}  // namespace cartomatic::sim
