// CARMEN robot logs (.clf, .log, optionally gzip-compressed): the format of the
// Freiburg SLAM benchmark logs (MIT CSAIL, Intel Research Lab).
//
// Parsed records (field lists in ../shared/data/README.md):
//   FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp host logger_timestamp
//   ROBOTLASER1 ... (explicit start angle, resolution and maximum range)
//   ODOM x y theta tv rv accel ipc_timestamp host logger_timestamp
// Everything else (PARAM, SYNC, NEFF, TRUEPOS, RLASER, RAWLASER*, '#' comments,
// blank lines, unknown records) is skipped and counted.
//
// FLASER carries no angles; CARMEN's convention (carmen_laser_get_fov) is a
// SICK scan starting at -90 degrees (to the right) with n = 181 / 361 beams
// spanning 180 degrees (1 / 0.5 degree steps) and n = 180 / 360 beams the same
// steps without the last beam. Other counts are taken to span 180 degrees.
// FLASER's x y theta is the laser pose in the log's corrected world frame and
// becomes LogScan::pose; odom_* becomes LogScan::odometry. For ROBOTLASER1,
// pose = laser_pose and odometry = robot_pose. ROBOTLASER1 remissions become
// LaserScan::intensities when there is one per reading (issue 15 §1).
#ifndef CARTOMATIC_SHARED_IO_CARMEN_LOG_H_
#define CARTOMATIC_SHARED_IO_CARMEN_LOG_H_

#include <cstddef>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/io/file_util.h"
#include "shared/io/laser_scan.h"
#include "shared/io/line_reader.h"

namespace cartomatic::io {

struct OdometryRecord {
  double timestamp = 0.0;  // ipc_timestamp, seconds.
  Pose2 pose;              // Odometry frame.
  double tv = 0.0;         // Translational velocity, m/s.
  double rv = 0.0;         // Rotational velocity, rad/s.
};

struct CarmenLog {
  std::vector<LogScan> scans;            // FLASER and ROBOTLASER1, in file order.
  std::vector<OdometryRecord> odometry;  // ODOM, in file order.
  size_t skipped_lines = 0;              // Comments, blank lines and other records.
};

struct CarmenOptions {
  double flaser_range_max = 80.0;  // FLASER readings at or above this are "no return" (81.91).
  int max_beams = 10'000;          // Larger beam counts are rejected as corrupt (kOutOfRange).
  size_t max_line_bytes = kMaxLogLineBytes;   // Longer lines: kOutOfRange, read no further.
  size_t max_file_bytes = kMaxDataFileBytes;  // Cap on the (decompressed) log: kOutOfRange.
  LogLimits limits;                           // Values beyond these: kOutOfRange.
};

// Parses a whole log. The first malformed record stops the parse with a Status
// naming "source_name:line: RECORD field 'name': problem": kDataLoss for
// truncated lines, wrong field counts, non-numbers and NaN/inf; kOutOfRange
// for negative ranges, absurd beam counts, values beyond options.limits and
// lines longer than max_line_bytes; kUnavailable if `in` fails.
Result<CarmenLog> ParseCarmenLog(std::istream& in, std::string_view source_name,
                                 const CarmenOptions& options = {});

// Reads a log file, compressed or not (gzip is recognised by its content, not
// its name), streaming: memory stays bounded by one line. kNotFound if
// missing, kInvalidArgument if not a regular file, kOutOfRange past
// max_file_bytes (compressed or decompressed), kDataLoss for a corrupt or
// truncated gzip.
Result<CarmenLog> ReadCarmenLog(const std::string& path, const CarmenOptions& options = {});

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_CARMEN_LOG_H_
