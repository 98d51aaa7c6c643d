#include "shared/io/mines_log.h"

#include <cmath>
#include <numbers>
#include <optional>

#include "shared/io/text_fields.h"

namespace cartomatic::io {
namespace {

constexpr size_t kTimestampColumn = 1;
constexpr size_t kLeftTicksColumn = 3;
constexpr size_t kRightTicksColumn = 4;
constexpr size_t kFirstRangeColumn = 25;

struct Ticks {
  int64_t left = 0;
  int64_t right = 0;
};

// Motion of the axle centre between two encoder readings, along an arc of
// constant curvature: chord length 2 (ds / dtheta) sin(dtheta / 2) at heading
// dtheta / 2.
Pose2 OdometryStep(const Ticks& from, const Ticks& to, const MinesLogOptions& o) {
  const double metres_per_tick = 2.0 * std::numbers::pi * o.wheel_radius / o.ticks_per_turn;
  const double dl = static_cast<double>(to.left - from.left) * metres_per_tick;
  const double dr = static_cast<double>(to.right - from.right) * metres_per_tick;
  const double ds = 0.5 * (dl + dr);
  const double dtheta = (dr - dl) / (2.0 * o.half_axle);
  const double chord = std::abs(dtheta) < 1e-9 ? ds : 2.0 * ds / dtheta * std::sin(0.5 * dtheta);
  return Pose2(chord * std::cos(0.5 * dtheta), chord * std::sin(0.5 * dtheta), dtheta);
}

class LineParser {
 public:
  LineParser(std::string_view source, size_t line, const std::vector<std::string_view>& fields)
      : source_(source), line_(line), fields_(fields) {}

  // Column numbers are 1-based, as in the format description. The value is
  // an integer with |v| <= limit; nullopt (and status() set) otherwise.
  std::optional<int64_t> Int(size_t column, std::string_view name, int64_t limit) {
    std::optional<int64_t> v = ParseInt(fields_[column - 1]);
    if (!v) {
      if (status_.ok()) {
        status_ = Error(StatusCode::kDataLoss, column, name,
                        StrCat({"not an integer: '", fields_[column - 1], "'"}));
      }
    } else if (*v < -limit || *v > limit) {
      if (status_.ok()) {
        status_ = Error(StatusCode::kOutOfRange, column, name,
                        StrCat({"implausible value ", fields_[column - 1],
                                " (allowed: |value| <= ", std::to_string(limit), ")"}));
      }
      v.reset();
    }
    return v;
  }

  Status Error(StatusCode code, size_t column, std::string_view name,
               const std::string& problem) const {
    return Status(code, StrCat({source_, ":", std::to_string(line_), ": column ",
                                std::to_string(column), " (", name, "): ", problem}));
  }

  const Status& status() const { return status_; }

 private:
  std::string_view source_;
  size_t line_;
  const std::vector<std::string_view>& fields_;
  Status status_;
};

}  // namespace

Result<MinesLog> ParseMinesLog(std::istream& in, std::string_view source_name,
                               const MinesLogOptions& options) {
  CARTO_CHECK(options.ticks_per_turn > 0 && options.wheel_radius > 0 && options.half_axle > 0 &&
              options.num_beams > 1 && options.field_of_view_deg > 0 && options.range_max > 0 &&
              options.limits.max_abs_timestamp >= 0 && options.limits.max_abs_timestamp <= 9e12 &&
              options.limits.max_range >= 0 && options.limits.max_range <= 9e15 &&
              options.max_abs_ticks >= 0 && options.max_abs_ticks <= (int64_t{1} << 61));
  const size_t columns = kFirstRangeColumn - 1 + static_cast<size_t>(options.num_beams);
  const double angle_min = -0.5 * DegToRad(options.field_of_view_deg);
  const double angle_increment = DegToRad(options.field_of_view_deg) / (options.num_beams - 1);

  MinesLog log;
  log.laser_offset = options.laser_offset;
  std::string line;
  std::vector<std::string_view> fields;
  size_t line_number = 0;
  Pose2 odometry;
  Ticks previous;
  // Bounds that keep every later integer operation (tick deltas, microseconds)
  // far from int64 overflow.
  const auto max_micros = static_cast<int64_t>(options.limits.max_abs_timestamp * 1e6);
  const auto max_mm = static_cast<int64_t>(options.limits.max_range * 1e3);
  while (true) {
    const LineRead read = ReadLineBounded(in, options.max_line_bytes, &line);
    if (read == LineRead::kEnd) break;
    ++line_number;
    if (read == LineRead::kTooLong) {
      return OutOfRangeError(
          StrCat({source_name, ":", std::to_string(line_number), ": line longer than ",
                  std::to_string(options.max_line_bytes), " bytes, the limit for a log line"}));
    }
    SplitFields(line, &fields);
    if (fields.empty()) continue;  // A trailing blank line is not a scan.
    LineParser parse(source_name, line_number, fields);
    if (fields.size() < columns) {
      return DataLossError(
          StrCat({source_name, ":", std::to_string(line_number), ": truncated: a scan line has ",
                  std::to_string(columns), " columns, this one ", std::to_string(fields.size())}));
    }
    const std::optional<int64_t> micros = parse.Int(kTimestampColumn, "timestamp", max_micros);
    const std::optional<int64_t> left =
        parse.Int(kLeftTicksColumn, "left ticks", options.max_abs_ticks);
    const std::optional<int64_t> right =
        parse.Int(kRightTicksColumn, "right ticks", options.max_abs_ticks);
    if (!parse.status().ok()) return parse.status();

    LogScan scan;
    scan.timestamp = static_cast<double>(*micros) * 1e-6;
    scan.laser.stamp = Time(Duration(*micros));
    scan.laser.range_min = kLogRangeMin;
    scan.laser.angle_min = angle_min;
    scan.laser.angle_increment = angle_increment;
    scan.laser.range_max = options.range_max;
    scan.laser.ranges.resize(static_cast<size_t>(options.num_beams));
    for (int k = 0; k < options.num_beams; ++k) {
      const size_t column = kFirstRangeColumn + k;
      const std::optional<int64_t> mm = ParseInt(fields[column - 1]);
      if (!mm || *mm < 0 || *mm > max_mm) {
        // Field names are built only on failure: this loop runs for every beam.
        const std::string name = StrCat({"range ", std::to_string(k + 1)});
        if (!mm) {
          return parse.Error(StatusCode::kDataLoss, column, name,
                             StrCat({"not an integer: '", fields[column - 1], "'"}));
        }
        if (*mm > max_mm) {
          return parse.Error(StatusCode::kOutOfRange, column, name,
                             StrCat({"implausible range ", std::to_string(*mm),
                                     " mm (allowed: up to ", std::to_string(max_mm), " mm)"}));
        }
        return parse.Error(StatusCode::kOutOfRange, column, name,
                           StrCat({"negative range ", std::to_string(*mm), " mm"}));
      }
      scan.laser.ranges[k] = static_cast<float>(static_cast<double>(*mm) * 1e-3);
    }
    const Ticks ticks{*left, *right};
    if (!log.scans.empty()) odometry = odometry * OdometryStep(previous, ticks, options);
    previous = ticks;
    scan.odometry = odometry;
    scan.has_odometry = true;
    scan.pose = odometry * options.laser_offset;
    log.scans.push_back(std::move(scan));
  }
  if (in.bad()) {
    return UnavailableError(std::string(source_name) + ": read error after line " +
                            std::to_string(line_number));
  }
  return log;
}

Result<MinesLog> ReadMinesLog(const std::string& path, const MinesLogOptions& options) {
  Result<std::unique_ptr<GzFileStreamBuf>> buffer =
      GzFileStreamBuf::Open(path, options.max_file_bytes);
  if (!buffer.ok()) return buffer.status();
  std::istream in(buffer->get());
  Result<MinesLog> log = ParseMinesLog(in, path, options);
  if (!(*buffer)->error().ok()) return (*buffer)->error();
  return log;
}

}  // namespace cartomatic::io
