#include "shared/io/carmen_log.h"

#include <cmath>
#include <numbers>
#include <optional>

#include "shared/io/text_fields.h"

namespace cartomatic::io {
namespace {

// Where a record is, for error messages.
struct Position {
  std::string_view source;
  size_t line = 0;
  std::string_view record;
};

Status FieldError(const Position& at, StatusCode code, std::string_view field,
                  std::string_view problem) {
  return Status(code, StrCat({at.source, ":", std::to_string(at.line), ": ", at.record, " field '",
                              field, "': ", problem}));
}

Status LineError(const Position& at, std::string_view problem) {
  return DataLossError(
      StrCat({at.source, ":", std::to_string(at.line), ": ", at.record, ": ", problem}));
}

// Reads consecutive fields of one line, keeping the first error. Each read
// returns a value even after an error so parsing code reads straight through
// and checks status() once per record.
class FieldReader {
 public:
  FieldReader(const Position& at, const std::vector<std::string_view>& fields)
      : at_(at), fields_(fields) {}

  // REQUIRES: the caller checked that the line has `index + 1` fields.
  double Finite(size_t index, std::string_view name) {
    const std::optional<double> v = ParseDouble(fields_[index]);
    if (!v) {
      Fail(StatusCode::kDataLoss, name, StrCat({"not a number: '", fields_[index], "'"}));
      return 0.0;
    }
    if (!std::isfinite(*v)) Fail(StatusCode::kDataLoss, name, "must be finite");
    return *v;
  }

  // A finite value with |v| <= limit.
  double Bounded(size_t index, std::string_view name, double limit) {
    const double v = Finite(index, name);
    if (ok() && !(std::abs(v) <= limit)) {
      Fail(StatusCode::kOutOfRange, name,
           StrCat({"implausible value ", fields_[index],
                   " (allowed: |value| <= ", FormatDouble(limit), ")"}));
    }
    return v;
  }

  // A range reading: finite and >= 0. `beam` is 1-based, as in "r1..rn".
  float Range(size_t index, size_t beam, double max_range) {
    const std::optional<double> v = ParseDouble(fields_[index]);
    if (v && *v >= 0.0 && *v <= max_range) return static_cast<float>(*v);
    if (!ok()) return 0.0f;
    const std::string name = StrCat({"range ", std::to_string(beam)});
    if (!v) {
      Fail(StatusCode::kDataLoss, name, StrCat({"not a number: '", fields_[index], "'"}));
    } else if (!std::isfinite(*v)) {
      Fail(StatusCode::kDataLoss, name, StrCat({"must be finite, got '", fields_[index], "'"}));
    } else if (*v < 0.0) {
      Fail(StatusCode::kOutOfRange, name, StrCat({"negative range ", fields_[index]}));
    } else {
      Fail(StatusCode::kOutOfRange, name,
           StrCat({"implausible range ", fields_[index], " m (allowed: up to ",
                   FormatDouble(max_range), " m)"}));
    }
    return 0.0f;
  }

  // A count in [min_count, max_count].
  int Count(size_t index, std::string_view name, int min_count, int max_count) {
    const std::optional<int64_t> v = ParseInt(fields_[index]);
    if (!v) {
      Fail(StatusCode::kDataLoss, name, StrCat({"not an integer: '", fields_[index], "'"}));
      return 0;
    }
    if (*v < min_count || *v > max_count) {
      Fail(StatusCode::kOutOfRange, name,
           StrCat({"absurd count ", std::to_string(*v), " (allowed: ", std::to_string(min_count),
                   " to ", std::to_string(max_count), ")"}));
      return 0;
    }
    return static_cast<int>(*v);
  }

  Pose2 PoseAt(size_t index, std::string_view x, std::string_view y, std::string_view theta,
               const LogLimits& limits) {
    const double px = Bounded(index, x, limits.max_abs_coordinate);
    const double py = Bounded(index + 1, y, limits.max_abs_coordinate);
    const double pt = Bounded(index + 2, theta, limits.max_abs_angle);
    return Pose2(px, py, pt);
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

 private:
  void Fail(StatusCode code, std::string_view field, std::string_view problem) {
    if (status_.ok()) status_ = FieldError(at_, code, field, problem);
  }

  const Position& at_;
  const std::vector<std::string_view>& fields_;
  Status status_;
};

// "truncated" when short, "does not match" when long: the count field decides
// where every later field is, so both mean the line cannot be trusted.
Status CheckFieldCount(const Position& at, size_t have, size_t want, std::string_view why) {
  if (have < want) {
    return LineError(at, StrCat({"truncated: ", why, " needs ", std::to_string(want),
                                 " fields, the line has ", std::to_string(have)}));
  }
  if (have > want) {
    return LineError(at, StrCat({why, " does not match the line: expected ", std::to_string(want),
                                 " fields, the line has ", std::to_string(have)}));
  }
  return Status::Ok();
}

double FlaserIncrement(int n) {
  constexpr double kPi = std::numbers::pi;
  if (n == 180 || n == 360) return kPi / n;
  return n > 1 ? kPi / (n - 1) : kPi;
}

Result<LogScan> ParseFlaser(const Position& at, const std::vector<std::string_view>& f,
                            const CarmenOptions& options) {
  constexpr size_t kTrailing = 9;  // x y theta odom_x odom_y odom_theta ipc host logger.
  if (f.size() < 2) return LineError(at, "truncated: no num_readings field");
  FieldReader read(at, f);
  const int n = read.Count(1, "num_readings", 1, options.max_beams);
  if (!read.ok()) return read.status();
  CARTO_RETURN_IF_ERROR(CheckFieldCount(at, f.size(), 2 + n + kTrailing,
                                        StrCat({"num_readings = ", std::to_string(n)})));
  LogScan scan;
  scan.laser.angle_min = -std::numbers::pi / 2.0;
  scan.laser.angle_increment = FlaserIncrement(n);
  scan.laser.range_max = options.flaser_range_max;
  scan.laser.ranges.resize(static_cast<size_t>(n));
  const LogLimits& limits = options.limits;
  for (int k = 0; k < n; ++k) scan.laser.ranges[k] = read.Range(2 + k, k + 1, limits.max_range);
  const size_t t = 2 + n;
  scan.pose = read.PoseAt(t, "x", "y", "theta", limits);
  scan.odometry = read.PoseAt(t + 3, "odom_x", "odom_y", "odom_theta", limits);
  scan.has_odometry = true;
  scan.timestamp = read.Bounded(t + 6, "ipc_timestamp", limits.max_abs_timestamp);
  scan.laser.stamp = TimeFromSeconds(scan.timestamp);
  scan.laser.range_min = kLogRangeMin;
  read.Bounded(t + 8, "logger_timestamp", limits.max_abs_timestamp);
  if (!read.ok()) return read.status();
  return scan;
}

Result<LogScan> ParseRobotLaser(const Position& at, const std::vector<std::string_view>& f,
                                const CarmenOptions& options) {
  // laser_type start_angle fov resolution max_range accuracy remission_mode.
  constexpr size_t kHead = 8;
  // laser pose (3), robot pose (3), tv rv forward_safety side_safety turn_axis,
  // ipc_timestamp host logger_timestamp.
  constexpr size_t kTrailing = 14;
  if (f.size() < kHead + 1) return LineError(at, "truncated: no num_readings field");
  FieldReader read(at, f);
  LogScan scan;
  const LogLimits& limits = options.limits;
  scan.laser.angle_min = read.Bounded(2, "start_angle", limits.max_abs_angle);
  read.Bounded(3, "field_of_view", limits.max_abs_angle);
  scan.laser.angle_increment = read.Bounded(4, "angular_resolution", limits.max_abs_angle);
  scan.laser.range_max = read.Bounded(5, "maximum_range", limits.max_range);
  const int n = read.Count(kHead, "num_readings", 1, options.max_beams);
  if (!read.ok()) return read.status();
  if (f.size() < kHead + 1 + n + 1) {
    return LineError(at, StrCat({"truncated: num_readings = ", std::to_string(n),
                                 " leaves no num_remissions field"}));
  }
  const size_t remissions_at = kHead + 1 + n;
  const int m = read.Count(remissions_at, "num_remissions", 0, options.max_beams);
  if (!read.ok()) return read.status();
  CARTO_RETURN_IF_ERROR(CheckFieldCount(
      at, f.size(), remissions_at + 1 + m + kTrailing,
      StrCat({"num_readings = ", std::to_string(n), " and num_remissions = ", std::to_string(m)})));
  scan.laser.ranges.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    scan.laser.ranges[k] = read.Range(kHead + 1 + k, k + 1, limits.max_range);
  }
  // Issue 15 §1: remissions kept when there is one per reading (as the
  // sensor reports them, remission_mode 1, or normalised, mode 2); another
  // count cannot be matched to the beams and is dropped.
  if (m == n) {
    scan.laser.intensities.resize(static_cast<size_t>(m));
    for (int k = 0; k < m; ++k) {
      const double v = read.Bounded(remissions_at + 1 + k, "remission", 1e9);
      if (read.ok() && v < 0.0) {
        return LineError(at, StrCat({"remission ", std::to_string(k + 1),
                                     " is negative: ", std::string(f[remissions_at + 1 + k])}));
      }
      scan.laser.intensities[k] = static_cast<float>(v);
    }
  }
  const size_t t = remissions_at + 1 + m;
  scan.pose = read.PoseAt(t, "laser_pose_x", "laser_pose_y", "laser_pose_theta", limits);
  scan.odometry = read.PoseAt(t + 3, "robot_pose_x", "robot_pose_y", "robot_pose_theta", limits);
  scan.has_odometry = true;
  scan.timestamp = read.Bounded(t + 11, "ipc_timestamp", limits.max_abs_timestamp);
  scan.laser.stamp = TimeFromSeconds(scan.timestamp);
  scan.laser.range_min = kLogRangeMin;
  read.Bounded(t + 13, "logger_timestamp", limits.max_abs_timestamp);
  if (!read.ok()) return read.status();
  return scan;
}

Result<OdometryRecord> ParseOdom(const Position& at, const std::vector<std::string_view>& f,
                                 const LogLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckFieldCount(at, f.size(), 10, "ODOM"));
  FieldReader read(at, f);
  OdometryRecord odom;
  odom.pose = read.PoseAt(1, "x", "y", "theta", limits);
  odom.tv = read.Bounded(4, "tv", limits.max_abs_velocity);
  odom.rv = read.Bounded(5, "rv", limits.max_abs_velocity);
  read.Bounded(6, "accel", limits.max_abs_velocity);
  odom.timestamp = read.Bounded(7, "ipc_timestamp", limits.max_abs_timestamp);
  read.Bounded(9, "logger_timestamp", limits.max_abs_timestamp);
  if (!read.ok()) return read.status();
  return odom;
}

}  // namespace

Result<CarmenLog> ParseCarmenLog(std::istream& in, std::string_view source_name,
                                 const CarmenOptions& options) {
  CarmenLog log;
  std::string line;
  std::vector<std::string_view> fields;
  Position at{source_name, 0, ""};
  while (true) {
    const LineRead read = ReadLineBounded(in, options.max_line_bytes, &line);
    if (read == LineRead::kEnd) break;
    ++at.line;
    if (read == LineRead::kTooLong) {
      return OutOfRangeError(
          StrCat({source_name, ":", std::to_string(at.line), ": line longer than ",
                  std::to_string(options.max_line_bytes), " bytes, the limit for a log line"}));
    }
    SplitFields(line, &fields);
    if (fields.empty() || fields[0].front() == '#') {
      ++log.skipped_lines;
      continue;
    }
    at.record = fields[0];
    if (fields[0] == "FLASER") {
      Result<LogScan> scan = ParseFlaser(at, fields, options);
      if (!scan.ok()) return scan.status();
      log.scans.push_back(std::move(scan).value());
    } else if (fields[0] == "ROBOTLASER1") {
      Result<LogScan> scan = ParseRobotLaser(at, fields, options);
      if (!scan.ok()) return scan.status();
      log.scans.push_back(std::move(scan).value());
    } else if (fields[0] == "ODOM") {
      const Result<OdometryRecord> odom = ParseOdom(at, fields, options.limits);
      if (!odom.ok()) return odom.status();
      log.odometry.push_back(*odom);
    } else {
      ++log.skipped_lines;
    }
  }
  if (in.bad()) {
    return UnavailableError(std::string(source_name) + ": read error after line " +
                            std::to_string(at.line));
  }
  return log;
}

Result<CarmenLog> ReadCarmenLog(const std::string& path, const CarmenOptions& options) {
  Result<std::unique_ptr<GzFileStreamBuf>> buffer =
      GzFileStreamBuf::Open(path, options.max_file_bytes);
  if (!buffer.ok()) return buffer.status();
  std::istream in(buffer->get());
  Result<CarmenLog> log = ParseCarmenLog(in, path, options);
  // A corrupt or capped stream usually shows up as a bad last line; report the cause.
  if (!(*buffer)->error().ok()) return (*buffer)->error();
  return log;
}

}  // namespace cartomatic::io
