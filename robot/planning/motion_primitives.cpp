#include "robot/planning/motion_primitives.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>

#include "shared/core/pose2.h"

namespace cartomatic::planning {
namespace {

constexpr std::array<std::array<int, 2>, 4> kFirstQuadrant = {{{1, 0}, {2, 1}, {1, 1}, {1, 2}}};
constexpr double kEps = 1e-9;

// A piece of a primitive's path: a line (curvature 0) or an arc.
struct Piece {
  double length = 0.0;     // m.
  double curvature = 0.0;  // 1/m, counter-clockwise positive.
};

// The shape of an arc primitive found for a start heading in the first quadrant.
struct ArcShape {
  int dx = 0;
  int dy = 0;
  std::vector<Piece> pieces;
  double length = std::numeric_limits<double>::infinity();
};

std::array<int, 2> Rotate90(std::array<int, 2> v, int times) {
  for (int i = 0; i < times; ++i) v = {-v[1], v[0]};
  return v;
}

int WrapHeading(int k) { return ((k % kNumHeadings) + kNumHeadings) % kNumHeadings; }

// Shortest arc+line or line+arc from heading k0 to heading k1 ending on a cell
// centre within the search range, with radius >= min_radius.
ArcShape FindArc(int k0, int k1, double min_radius, const LatticeOptions& o) {
  const double t0 = HeadingAngle(k0);
  const double turn = NormalizeAngle(HeadingAngle(k1) - t0);
  const double t1 = t0 + turn;
  const Eigen::Vector2d u0(std::cos(t0), std::sin(t0));
  const Eigen::Vector2d u1(std::cos(t1), std::sin(t1));
  // End of an arc of signed radius R from t0 to t1 is R * chord.
  const Eigen::Vector2d chord(std::sin(t1) - std::sin(t0), std::cos(t0) - std::cos(t1));
  const int range = static_cast<int>(std::ceil(o.max_primitive_length / o.resolution));
  ArcShape best;
  for (int dy = -range; dy <= range; ++dy) {
    for (int dx = -range; dx <= range; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const Eigen::Vector2d p(dx * o.resolution, dy * o.resolution);
      for (int arc_first = 1; arc_first >= 0; --arc_first) {
        // Solve p = R * chord + L * line_dir for (R, L).
        const Eigen::Vector2d& line_dir = arc_first ? u1 : u0;
        const double det = chord.x() * line_dir.y() - chord.y() * line_dir.x();
        if (std::abs(det) < 1e-12) continue;
        const double radius = (p.x() * line_dir.y() - p.y() * line_dir.x()) / det;
        const double line = (chord.x() * p.y() - chord.y() * p.x()) / det;
        if (radius * turn <= 0.0 || std::abs(radius) < min_radius - kEps) continue;
        if (line < -kEps) continue;
        const double length = std::abs(radius * turn) + std::max(0.0, line);
        if (length > o.max_primitive_length + kEps || length >= best.length - kEps) continue;
        best.dx = dx;
        best.dy = dy;
        best.length = length;
        const Piece arc{std::abs(radius * turn), 1.0 / radius};
        best.pieces.clear();
        if (arc_first) {
          best.pieces.push_back(arc);
          if (line > kEps) best.pieces.push_back({line, 0.0});
        } else {
          if (line > kEps) best.pieces.push_back({line, 0.0});
          best.pieces.push_back(arc);
        }
      }
    }
  }
  return best;
}

// Groups consecutive samples by lattice cell (offsets from the start cell).
std::vector<CellVisit> ComputeVisits(const std::vector<PrimitiveSample>& samples,
                                     double resolution) {
  std::vector<CellVisit> visits;
  double previous_t = 0.0;
  for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
    const PrimitiveSample& s = samples[i];
    const int cx = static_cast<int>(std::floor(s.x / resolution + 0.5));
    const int cy = static_cast<int>(std::floor(s.y / resolution + 0.5));
    if (visits.empty() || visits.back().dx != cx || visits.back().dy != cy) {
      visits.push_back({cx, cy, 0.0, i, 0});
    }
    visits.back().dt += s.t - previous_t;
    visits.back().num_samples++;
    previous_t = s.t;
  }
  return visits;
}

// A moving primitive (straight or arc) over `pieces` with the speed going
// from v0 to v1 at constant acceleration along the path. Returns false if the
// speeds are not reachable within the length or a track would exceed its limit.
bool MakeMoving(int k0, int k1, int i0, int i1, int dx, int dy, const std::vector<Piece>& pieces,
                const LatticeOptions& o, MotionPrimitive& out) {
  const double v0 = o.speeds[i0];
  const double v1 = o.speeds[i1];
  if (v0 + v1 <= 0.0) return false;
  double total = 0.0;
  for (const Piece& p : pieces) total += p.length;
  const double accel = (v1 * v1 - v0 * v0) / (2.0 * total);
  if (std::abs(accel) > o.limits.max_track_acceleration + kEps) return false;
  const auto speed_at = [&](double s) { return std::sqrt(std::max(0.0, v0 * v0 + 2 * accel * s)); };
  const auto time_at = [&](double s) {
    if (std::abs(accel) < kEps) return s / v0;
    return (speed_at(s) - v0) / accel;
  };
  // Track limit at both ends of each piece (the speed is monotone along it).
  double s = 0.0;
  for (const Piece& p : pieces) {
    for (double at : {s, s + p.length}) {
      const double v = speed_at(at);
      if (TrackSpeedFor(v, p.curvature * v, o.limits) > o.limits.max_track_speed + kEps) {
        return false;
      }
    }
    s += p.length;
  }

  out = MotionPrimitive();
  out.kind = k0 == k1 ? MotionPrimitive::Kind::kStraight : MotionPrimitive::Kind::kArc;
  out.start_heading = k0;
  out.end_heading = k1;
  out.start_speed = i0;
  out.end_speed = i1;
  out.dx = dx;
  out.dy = dy;
  out.length = total;
  out.duration = time_at(total);
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double theta = HeadingAngle(k0);
  s = 0.0;
  for (const Piece& p : pieces) {
    // Footprint corners move up to (1 + ρ|κ|) times as far as the centre.
    const double step = o.sample_spacing / (1.0 + o.footprint_radius * std::abs(p.curvature));
    const int n = std::max(1, static_cast<int>(std::ceil(p.length / step)));
    const Eigen::Vector2d piece_start = position;
    const double theta_start = theta;
    for (int i = 1; i <= n; ++i) {
      const double ds = p.length * i / n;
      if (p.curvature == 0.0) {
        position = piece_start + ds * Eigen::Vector2d(std::cos(theta_start), std::sin(theta_start));
        theta = theta_start;
      } else {
        theta = theta_start + p.curvature * ds;
        position = piece_start + Eigen::Vector2d(std::sin(theta) - std::sin(theta_start),
                                                 std::cos(theta_start) - std::cos(theta)) /
                                     p.curvature;
      }
      // theta is not wrapped here, so the yaw rate below is the plain difference.
      out.samples.push_back(
          {position.x(), position.y(), theta, time_at(s + ds), speed_at(s + ds), 0.0});
    }
    s += p.length;
  }
  // Yaw rate of a sample: the mean over the interval that ends there (the
  // curvature times the mean speed), so samples integrate exactly.
  double previous_theta = HeadingAngle(k0);
  double previous_t = 0.0;
  for (PrimitiveSample& sample : out.samples) {
    sample.w = (sample.theta - previous_theta) / (sample.t - previous_t);
    previous_theta = sample.theta;
    previous_t = sample.t;
    sample.theta = NormalizeAngle(sample.theta);
  }
  // The lattice is exact: the last sample is the end state up to rounding.
  PrimitiveSample& last = out.samples.back();
  CARTO_CHECK(std::abs(last.x - dx * o.resolution) < 1e-6 &&
              std::abs(last.y - dy * o.resolution) < 1e-6 &&
              std::abs(NormalizeAngle(last.theta - HeadingAngle(k1))) < 1e-6);
  last.x = dx * o.resolution;
  last.y = dy * o.resolution;
  last.theta = HeadingAngle(k1);
  last.t = out.duration;
  last.v = v1;
  out.visits = ComputeVisits(out.samples, o.resolution);
  return true;
}

MotionPrimitive MakeTurnInPlace(int k0, int k1, const LatticeOptions& o) {
  MotionPrimitive out;
  out.kind = MotionPrimitive::Kind::kTurnInPlace;
  out.start_heading = k0;
  out.end_heading = k1;
  const double t0 = HeadingAngle(k0);
  const double turn = NormalizeAngle(HeadingAngle(k1) - t0);
  out.duration = std::abs(turn) / o.turn_in_place_rate;
  const double w = std::copysign(o.turn_in_place_rate, turn);
  const int n = std::max(
      1, static_cast<int>(std::ceil(o.footprint_radius * std::abs(turn) / o.sample_spacing)));
  for (int i = 1; i <= n; ++i) {
    out.samples.push_back(
        {0.0, 0.0, NormalizeAngle(t0 + turn * i / n), out.duration * i / n, 0.0, w});
  }
  out.samples.back().theta = HeadingAngle(k1);
  out.visits = ComputeVisits(out.samples, o.resolution);
  return out;
}

}  // namespace

double TrackSpeedFor(double v, double w, const DriveLimits& limits) {
  return std::abs(v) + std::abs(w) * limits.track_separation / (2.0 * limits.skid_factor);
}

Status ValidateLatticeOptions(const LatticeOptions& o) {
  const DriveLimits& l = o.limits;
  if (!(o.resolution > 0.0)) return InvalidArgumentError("lattice resolution must be > 0");
  if (!(l.track_separation > 0.0 && l.max_track_speed > 0.0 && l.max_track_acceleration > 0.0 &&
        l.skid_factor > 0.0)) {
    return InvalidArgumentError("drive limits must be > 0");
  }
  if (o.speeds.size() < 2 || o.speeds.front() != 0.0) {
    return InvalidArgumentError("lattice speeds must start at 0 and have a moving speed");
  }
  for (size_t i = 1; i < o.speeds.size(); ++i) {
    if (!(o.speeds[i] > o.speeds[i - 1])) {
      return InvalidArgumentError("lattice speeds must increase");
    }
    // Every speed change between neighbours fits within the shortest move.
    const double need = o.speeds[i] * o.speeds[i] - o.speeds[i - 1] * o.speeds[i - 1];
    if (need > 2.0 * l.max_track_acceleration * o.resolution + kEps) {
      return InvalidArgumentError("lattice speeds " + std::to_string(o.speeds[i - 1]) + " -> " +
                                  std::to_string(o.speeds[i]) + " m/s need more than one " +
                                  std::to_string(o.resolution) +
                                  " m move at the acceleration limit");
    }
  }
  if (o.speeds.back() > l.max_track_speed + kEps) {
    return InvalidArgumentError("top lattice speed above the track speed limit");
  }
  if (!(o.turn_in_place_rate > 0.0) ||
      TrackSpeedFor(0.0, o.turn_in_place_rate, l) > l.max_track_speed + kEps) {
    return InvalidArgumentError("turn-in-place rate must be > 0 and within the track speed limit");
  }
  if (o.max_turn_steps < 1 || o.max_turn_steps > 3) {
    return InvalidArgumentError("max_turn_steps must be 1..3");
  }
  if (!(o.sample_spacing > 0.0) || o.footprint_radius < 0.0 || o.min_turn_radius < 0.0 ||
      !(o.max_primitive_length >= o.resolution)) {
    return InvalidArgumentError("sample spacing, footprint radius or primitive length invalid");
  }
  return Status::Ok();
}

std::array<int, 2> HeadingVector(int k) {
  k = WrapHeading(k);
  return Rotate90(kFirstQuadrant[k % 4], k / 4);
}

double HeadingAngle(int k) {
  const std::array<int, 2> v = HeadingVector(k);
  return NormalizeAngle(std::atan2(static_cast<double>(v[1]), static_cast<double>(v[0])));
}

int NearestHeading(double theta) {
  int best = 0;
  double best_error = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kNumHeadings; ++k) {
    const double error = std::abs(NormalizeAngle(theta - HeadingAngle(k)));
    if (error < best_error - 1e-12) {
      best = k;
      best_error = error;
    }
  }
  return best;
}

MotionPrimitiveSet MotionPrimitiveSet::Build(const LatticeOptions& options) {
  const Status valid = ValidateLatticeOptions(options);
  if (!valid.ok()) {
    std::fprintf(stderr, "MotionPrimitiveSet::Build: %s\n", valid.ToString().c_str());
    std::abort();
  }
  MotionPrimitiveSet set;
  set.options_ = options;
  const int num_speeds = set.num_speeds();
  set.by_start_.resize(kNumHeadings * num_speeds);
  const auto add = [&set, num_speeds](MotionPrimitive p) {
    set.by_start_[p.start_heading * num_speeds + p.start_speed].push_back(
        static_cast<int>(set.all_.size()));
    set.all_.push_back(std::move(p));
  };

  // Arc shapes for the four headings of the first quadrant; the others are
  // their rotations by 90°, which map the lattice onto itself. One shape per
  // moving speed: the tightest radius whose outer track stays within the limit
  // at that speed, |v| (1 + B / (2 skid R)) <= max track speed.
  struct ArcFamily {
    int turn;   // In lattice headings.
    int speed;  // The shape is used for speed pairs whose faster speed is this one.
    ArcShape shape;
  };
  std::vector<std::vector<ArcFamily>> base_arcs(4);
  const DriveLimits& l = options.limits;
  for (int s = 1; s < num_speeds; ++s) {
    const double v = options.speeds[s];
    const double spare = l.max_track_speed - v;
    if (spare <= kEps) continue;  // No track speed left to turn with.
    const double radius =
        std::max(options.min_turn_radius, v * l.track_separation / (2.0 * l.skid_factor * spare));
    for (int k = 0; k < 4; ++k) {
      for (int steps = 1; steps <= options.max_turn_steps; ++steps) {
        for (int sign : {1, -1}) {
          ArcShape shape = FindArc(k, WrapHeading(k + sign * steps), radius, options);
          if (!shape.pieces.empty()) base_arcs[k].push_back({sign * steps, s, std::move(shape)});
        }
      }
    }
  }

  MotionPrimitive p;
  for (int k = 0; k < kNumHeadings; ++k) {
    const std::array<int, 2> d = HeadingVector(k);
    const double length = std::hypot(d[0], d[1]) * options.resolution;
    for (int i0 = 0; i0 < num_speeds; ++i0) {
      for (int i1 = 0; i1 < num_speeds; ++i1) {
        if (MakeMoving(k, k, i0, i1, d[0], d[1], {{length, 0.0}}, options, p)) add(std::move(p));
      }
    }
    for (const ArcFamily& arc : base_arcs[k % 4]) {
      const std::array<int, 2> end = Rotate90({arc.shape.dx, arc.shape.dy}, k / 4);
      for (int i0 = 0; i0 < num_speeds; ++i0) {
        for (int i1 = 0; i1 < num_speeds; ++i1) {
          if (std::max(i0, i1) != arc.speed) continue;
          if (MakeMoving(k, WrapHeading(k + arc.turn), i0, i1, end[0], end[1], arc.shape.pieces,
                         options, p)) {
            add(std::move(p));
          }
        }
      }
    }
    for (int sign : {1, -1}) add(MakeTurnInPlace(k, WrapHeading(k + sign), options));
  }
  return set;
}

}  // namespace cartomatic::planning
