// Trajectory files: the poses a SLAM run estimated, one per scan, as written by
// `cartomatic slam` and read by `cartomatic eval`. Text, one pose per line:
//
//   timestamp x y theta
//
// timestamp in seconds on the log's clock (CARMEN ipc_timestamp), written with
// 6 decimals as CARMEN prints it; x, y in metres and theta in radians in the
// map frame. Fields are separated by spaces or tabs; '#' starts a comment that
// runs to the end of the line; blank lines are skipped. The writer starts the
// file with a '#' header line. Poses may come in any order.
#ifndef CARTOMATIC_SHARED_IO_TRAJECTORY_FILE_H_
#define CARTOMATIC_SHARED_IO_TRAJECTORY_FILE_H_

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::io {

struct TrajectoryPose {
  double timestamp = 0.0;  // Seconds.
  Pose2 pose;              // Map frame.
};

// The file's text. x, y and theta are written exactly (shortest text that
// parses back to the same double); the timestamp with 6 decimals.
// kInvalidArgument naming the pose if a value is not finite.
Result<std::string> FormatTrajectory(std::span<const TrajectoryPose> poses);

// Writes the file atomically (file_util.h): kInvalidArgument as above,
// kNotFound if the folder does not exist, kUnavailable if writing fails.
Status WriteTrajectory(const std::string& path, std::span<const TrajectoryPose> poses);

// Parses a whole file. kDataLoss naming "source_name:line: ..." for a line
// without exactly 4 fields, and "source_name:line: field 'x': ..." for a value
// that is not a finite number.
Result<std::vector<TrajectoryPose>> ParseTrajectory(std::string_view text,
                                                    std::string_view source_name);

// kNotFound if the file does not exist, kUnavailable if it cannot be read.
Result<std::vector<TrajectoryPose>> ReadTrajectory(const std::string& path);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_TRAJECTORY_FILE_H_
