// Relations files of the Freiburg SLAM benchmark, the ground truth of the
// metric of Kümmerle et al., "On measuring the accuracy of SLAM algorithms",
// Autonomous Robots 27(4), 2009 (e.g. ../shared/data/slam/mit-csail.relations).
// Text, one relation per line:
//
//   t1 t2 x y z roll pitch yaw
//
// the pose of the robot at time t2 in its frame at time t1 (metres, radians);
// t1 and t2 are CARMEN ipc_timestamps of the log's scans. Fields are separated
// by spaces or tabs; '#' comments and blank lines are skipped (the official
// files have none).
//
// Planar only: roll and pitch must be 0, otherwise x, y and yaw are not the
// planar relation. z is read and dropped: with roll = pitch = 0 it does not
// change the SE(2) part (the official files write 0).
#ifndef CARTOMATIC_SHARED_IO_RELATIONS_FILE_H_
#define CARTOMATIC_SHARED_IO_RELATIONS_FILE_H_

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::io {

struct RelationRecord {
  double t1 = 0.0;  // Seconds.
  double t2 = 0.0;  // Seconds.
  Pose2 delta;      // Pose at t2 in the frame at t1: (x, y, yaw).
  size_t line = 0;  // 1-based line in the file, for messages.
};

// Largest |roll| or |pitch| accepted as 0 (radians): files print 5 decimals.
inline constexpr double kPlanarTolerance = 1e-9;

// Parses a whole file, in file order. kDataLoss naming "source_name:line: ..."
// for a line without exactly 8 fields and "source_name:line: field 'yaw': ..."
// for a value that is not a finite number; kOutOfRange naming the field for a
// non-zero roll or pitch.
Result<std::vector<RelationRecord>> ParseRelations(std::string_view text,
                                                   std::string_view source_name);

// kNotFound if the file does not exist, kUnavailable if it cannot be read.
Result<std::vector<RelationRecord>> ReadRelations(const std::string& path);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_RELATIONS_FILE_H_
