// The Paris Mines rover log (tinySLAM / CoreSLAM authors; BreezySLAM's
// examples/exp2.dat): one text line per scan, whitespace-separated integers.
//
//   column 1        timestamp, microseconds
//   column 2        unused here
//   columns 3, 4    left and right wheel encoder counts (ticks, cumulative)
//   columns 5..24   unused here
//   columns 25..706 the 682 Hokuyo URG-04LX ranges in millimetres, 0 = no return
//   column 707..    ignored (exp2.dat has one trailing column, which BreezySLAM's
//                   reader drops as well)
//
// Laser model (BreezySLAM's URG04LX: 682 beams over 240 degrees at 10 Hz):
// beam 0 at -120 degrees (to the right, the URG's scan order), the last at
// +120, so angle_increment = 240 / 681 degrees. range_max is the URG-04LX's
// 5.6 m reach: the log holds real returns beyond BreezySLAM's 4 m
// "no detection" distance, which is an algorithm parameter, not a data code.
//
// Odometry: differential drive from the tick deltas (2000 ticks per wheel
// turn, wheel radius 77 mm, half axle 165 mm), integrated along arcs; the pose
// at the first scan is the identity. LogScan::odometry is the axle-centre
// pose; LogScan::pose is odometry * laser_offset (the log has no corrected
// pose, so this is odometry, not ground truth).
#ifndef CARTOMATIC_SHARED_IO_MINES_LOG_H_
#define CARTOMATIC_SHARED_IO_MINES_LOG_H_

#include <cstdint>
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

struct MinesLogOptions {
  double ticks_per_turn = 2000.0;               // Encoder ticks per wheel revolution.
  double wheel_radius = 0.077;                  // Metres.
  double half_axle = 0.165;                     // Half the wheel separation, metres.
  Pose2 laser_offset = Pose2(0.145, 0.0, 0.0);  // Laser in the robot frame: ahead of the axle.
  int num_beams = 682;                          // Ranges per line, from column 25.
  double field_of_view_deg = 240.0;             // Span from the first to the last beam.
  double range_max = 5.6;                       // Metres; URG-04LX maximum range.
  size_t max_line_bytes = kMaxLogLineBytes;     // Longer lines: kOutOfRange, read no further.
  size_t max_file_bytes = kMaxDataFileBytes;    // Cap on the (decompressed) log: kOutOfRange.
  LogLimits limits;                             // Timestamps and ranges beyond: kOutOfRange.
  int64_t max_abs_ticks = int64_t{1} << 50;     // Encoder counts beyond: kOutOfRange.
};

struct MinesLog {
  std::vector<LogScan> scans;  // One per line, in file order.
  Pose2 laser_offset;          // Laser pose in the robot (axle) frame.
};

// Parses a whole log. Errors are kDataLoss naming "source_name:line: column c
// (field): problem" for short lines and non-integers, kOutOfRange for negative
// ranges, values beyond options.limits / max_abs_ticks and lines longer than
// max_line_bytes, kUnavailable if `in` fails.
// REQUIRES: options are positive (CHECKed).
Result<MinesLog> ParseMinesLog(std::istream& in, std::string_view source_name,
                               const MinesLogOptions& options = {});

// Reads a log file, plain or gzip-compressed, streaming. kNotFound if the file
// does not exist, kInvalidArgument if it is not a regular file, kOutOfRange past
// max_file_bytes, kDataLoss for a corrupt gzip.
Result<MinesLog> ReadMinesLog(const std::string& path, const MinesLogOptions& options = {});

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_MINES_LOG_H_
