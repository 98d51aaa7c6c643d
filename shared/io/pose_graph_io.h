// Pose graphs as g2o text files (Kümmerle et al., "g2o: a general framework
// for graph optimization", ICRA 2011), the format g2o_viewer, g2o and the
// public benchmark graphs (M3500, Intel, CSAIL as published by Carlone) use:
//
//   VERTEX_SE2 id x y theta
//   EDGE_SE2 from to dx dy dtheta I11 I12 I13 I22 I23 I33
//   FIX id
//
// The information matrix is the upper triangle of the measurement's inverse
// covariance, row by row; the residual convention is PoseGraph's (g2o's
// EdgeSE2). Vertex ids are written as the node indices; read back, they are
// mapped to indices in the order the vertices appear. g2o has no edge kinds:
// the reader marks an edge between nodes that are not consecutive (|to - from|
// != 1) as a robust loop closure, the others as odometry.
#ifndef CARTOMATIC_SHARED_IO_POSE_GRAPH_IO_H_
#define CARTOMATIC_SHARED_IO_POSE_GRAPH_IO_H_

#include <string>
#include <string_view>

#include "shared/core/status.h"
#include "shared/mapping/pose_graph.h"

namespace cartomatic::io {

// The file's text; values are written exactly (shortest round-trip text).
// kInvalidArgument naming the node or edge if a value is not finite.
Result<std::string> FormatG2o(const mapping::PoseGraph& graph);

// Writes atomically: errors as FormatG2o, kNotFound if the folder does not
// exist, kUnavailable if writing fails.
Status WriteG2o(const std::string& path, const mapping::PoseGraph& graph);

// Parses VERTEX_SE2, EDGE_SE2 and FIX lines; other g2o types (3D, landmarks)
// are kDataLoss, so a graph is never read in part. kDataLoss naming
// "source_name:line: ..." for a wrong field count, a value that is not a finite
// number, a duplicate vertex, an edge or FIX of an unknown vertex, or an
// information matrix that is not positive definite.
Result<mapping::PoseGraph> ParseG2o(std::string_view text, std::string_view source_name);

// kNotFound if the file does not exist, kUnavailable if it cannot be read.
Result<mapping::PoseGraph> ReadG2o(const std::string& path);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_POSE_GRAPH_IO_H_
