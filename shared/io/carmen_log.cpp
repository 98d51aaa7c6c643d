#include "shared/io/carmen_log.h"

#include <zlib.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <streambuf>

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

  // A range reading: finite and >= 0. `beam` is 1-based, as in "r1..rn".
  float Range(size_t index, size_t beam) {
    const std::optional<double> v = ParseDouble(fields_[index]);
    if (v && std::isfinite(*v) && *v >= 0.0) return static_cast<float>(*v);
    if (!ok()) return 0.0f;
    const std::string name = StrCat({"range ", std::to_string(beam)});
    if (!v) {
      Fail(StatusCode::kDataLoss, name, StrCat({"not a number: '", fields_[index], "'"}));
    } else if (!std::isfinite(*v)) {
      Fail(StatusCode::kDataLoss, name, StrCat({"must be finite, got '", fields_[index], "'"}));
    } else {
      Fail(StatusCode::kOutOfRange, name, StrCat({"negative range ", fields_[index]}));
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

  Pose2 PoseAt(size_t index, std::string_view x, std::string_view y, std::string_view theta) {
    const double px = Finite(index, x);
    const double py = Finite(index + 1, y);
    const double pt = Finite(index + 2, theta);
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
  for (int k = 0; k < n; ++k) scan.laser.ranges[k] = read.Range(2 + k, k + 1);
  const size_t t = 2 + n;
  scan.pose = read.PoseAt(t, "x", "y", "theta");
  scan.odometry = read.PoseAt(t + 3, "odom_x", "odom_y", "odom_theta");
  scan.has_odometry = true;
  scan.timestamp = read.Finite(t + 6, "ipc_timestamp");
  scan.laser.stamp = TimeFromSeconds(scan.timestamp);
  scan.laser.range_min = kLogRangeMin;
  read.Finite(t + 8, "logger_timestamp");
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
  scan.laser.angle_min = read.Finite(2, "start_angle");
  read.Finite(3, "field_of_view");
  scan.laser.angle_increment = read.Finite(4, "angular_resolution");
  scan.laser.range_max = read.Finite(5, "maximum_range");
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
  for (int k = 0; k < n; ++k) scan.laser.ranges[k] = read.Range(kHead + 1 + k, k + 1);
  const size_t t = remissions_at + 1 + m;
  scan.pose = read.PoseAt(t, "laser_pose_x", "laser_pose_y", "laser_pose_theta");
  scan.odometry = read.PoseAt(t + 3, "robot_pose_x", "robot_pose_y", "robot_pose_theta");
  scan.has_odometry = true;
  scan.timestamp = read.Finite(t + 11, "ipc_timestamp");
  scan.laser.stamp = TimeFromSeconds(scan.timestamp);
  scan.laser.range_min = kLogRangeMin;
  read.Finite(t + 13, "logger_timestamp");
  if (!read.ok()) return read.status();
  return scan;
}

Result<OdometryRecord> ParseOdom(const Position& at, const std::vector<std::string_view>& f) {
  CARTO_RETURN_IF_ERROR(CheckFieldCount(at, f.size(), 10, "ODOM"));
  FieldReader read(at, f);
  OdometryRecord odom;
  odom.pose = read.PoseAt(1, "x", "y", "theta");
  odom.tv = read.Finite(4, "tv");
  odom.rv = read.Finite(5, "rv");
  read.Finite(6, "accel");
  odom.timestamp = read.Finite(7, "ipc_timestamp");
  read.Finite(9, "logger_timestamp");
  if (!read.ok()) return read.status();
  return odom;
}

// A std::streambuf over a zlib gzFile, so compressed and plain logs go through
// the same istream parser without inflating the whole file in memory. gzread
// passes uncompressed files through unchanged. Owns the gzFile.
class GzStreamBuf final : public std::streambuf {
 public:
  explicit GzStreamBuf(gzFile file) : file_(file) {}
  ~GzStreamBuf() override { gzclose(file_); }
  GzStreamBuf(const GzStreamBuf&) = delete;
  GzStreamBuf& operator=(const GzStreamBuf&) = delete;

  // Empty unless decompression failed or the stream ended mid-way.
  const std::string& error() const { return error_; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const int n = gzread(file_, buffer_.data(), static_cast<unsigned>(buffer_.size()));
    if (n <= 0) {
      int code = Z_OK;
      const char* message = gzerror(file_, &code);
      if (n < 0 || code != Z_OK) error_ = message ? message : "gzip error";
      return traits_type::eof();
    }
    setg(buffer_.data(), buffer_.data(), buffer_.data() + n);
    return traits_type::to_int_type(*gptr());
  }

 private:
  gzFile file_;
  std::array<char, 1 << 16> buffer_;
  std::string error_;
};

}  // namespace

Result<CarmenLog> ParseCarmenLog(std::istream& in, std::string_view source_name,
                                 const CarmenOptions& options) {
  CarmenLog log;
  std::string line;
  std::vector<std::string_view> fields;
  Position at{source_name, 0, ""};
  while (std::getline(in, line)) {
    ++at.line;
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
      const Result<OdometryRecord> odom = ParseOdom(at, fields);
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
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError(path + ": no such file");
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr) return UnavailableError(path + ": cannot open");
  GzStreamBuf buffer(file);
  std::istream in(&buffer);
  Result<CarmenLog> log = ParseCarmenLog(in, path, options);
  // A corrupt stream usually shows up as a bad last line; report the cause.
  if (!buffer.error().empty()) {
    return DataLossError(path + ": corrupt or truncated gzip data: " + buffer.error());
  }
  return log;
}

}  // namespace cartomatic::io
