#include "shared/io/trajectory_file.h"

#include <array>
#include <charconv>
#include <cmath>
#include <optional>

#include "shared/io/file_util.h"
#include "shared/io/text_fields.h"

namespace cartomatic::io {
namespace {

constexpr std::array<std::string_view, 4> kFieldNames = {"timestamp", "x", "y", "theta"};

std::string FixedSixDecimals(double value) {
  std::array<char, 400> buffer;  // The largest double has 309 digits before the point.
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                       std::chars_format::fixed, 6);
  CARTO_CHECK(ec == std::errc());  // The caller checked that value is finite.
  return std::string(buffer.data(), end);
}

}  // namespace

Result<std::string> FormatTrajectory(std::span<const TrajectoryPose> poses) {
  std::string out = "# timestamp x y theta (s, m, m, rad)\n";
  out.reserve(out.size() + poses.size() * 64);
  for (size_t k = 0; k < poses.size(); ++k) {
    const TrajectoryPose& p = poses[k];
    const std::array<double, 4> values = {p.timestamp, p.pose.x(), p.pose.y(), p.pose.theta()};
    for (size_t f = 0; f < values.size(); ++f) {
      if (!std::isfinite(values[f])) {
        return InvalidArgumentError(StrCat({"trajectory pose ", std::to_string(k), ": ",
                                            kFieldNames[f], " is not a finite number"}));
      }
    }
    out += FixedSixDecimals(p.timestamp);
    for (size_t f = 1; f < values.size(); ++f) {
      out += ' ';
      out += FormatDouble(values[f]);
    }
    out += '\n';
  }
  return out;
}

Status WriteTrajectory(const std::string& path, std::span<const TrajectoryPose> poses) {
  Result<std::string> text = FormatTrajectory(poses);
  if (!text.ok()) return text.status().WithContext(path);
  return WriteFileAtomically(path, *text);
}

Result<std::vector<TrajectoryPose>> ParseTrajectory(std::string_view text,
                                                    std::string_view source_name) {
  std::vector<TrajectoryPose> poses;
  FieldLines lines(text);
  while (lines.Next()) {
    const std::vector<std::string_view>& fields = lines.fields();
    const size_t line_number = lines.line_number();
    const std::string where = StrCat({source_name, ":", std::to_string(line_number), ": "});
    if (fields.size() != kFieldNames.size()) {
      return DataLossError(StrCat(
          {where, "expected 4 fields (timestamp x y theta), got ", std::to_string(fields.size())}));
    }
    std::array<double, 4> values{};
    for (size_t f = 0; f < fields.size(); ++f) {
      const std::optional<double> v = ParseDouble(fields[f]);
      if (!v || !std::isfinite(*v)) {
        return DataLossError(StrCat({where, "field '", kFieldNames[f], "': ",
                                     v ? "not finite" : "not a number", ": '", fields[f], "'"}));
      }
      values[f] = *v;
    }
    poses.push_back({.timestamp = values[0], .pose = Pose2(values[1], values[2], values[3])});
  }
  return poses;
}

Result<std::vector<TrajectoryPose>> ReadTrajectory(const std::string& path) {
  Result<std::string> text = ReadFileToString(path, kMaxDataFileBytes);
  if (!text.ok()) return text.status();
  return ParseTrajectory(*text, path);
}

}  // namespace cartomatic::io
