// A 2D pose graph and its sparse pose adjustment (Konolige et al., "Efficient
// sparse pose adjustment for 2D mapping", IROS 2010; the back end of graph
// SLAM in Kümmerle et al. 2009 and of Cartographer, Hess et al. 2016).
//
// Nodes are poses in one world frame (keyframes of one robot, or of every
// robot when the station joins their trajectories); edges are measured
// relative poses z_ij = x_i^-1 * x_j with an information matrix (the inverse
// covariance, in the frame of node i: x, y, theta). The solver minimises
//     sum_ij rho(e_ij^T Omega_ij e_ij),   e_ij = log(z_ij^-1 * (x_i^-1 * x_j))
// by Levenberg–Marquardt on the sparse normal equations (Eigen's sparse
// Cholesky, SimplicialLDLT with AMD ordering, analysed once per solve), with rho the identity for
// trusted edges (front-end odometry) and a robust loss (Huber or Cauchy, by iteratively reweighted
// least squares) for loop closures, so that one wrong closure bends the map by little and shows as
// a large residual. Fixed nodes anchor the gauge (the first node of a robot whose start pose is
// known); a graph without a fixed node holds its first node.
//
// The residual is SPA's (Konolige 2010, Eq. 2; g2o's EdgeSE2):
//     e = [R_z^T (R_i^T (t_j - t_i) - t_z);  wrap(theta_j - theta_i - theta_z)],
// the translation and angle of z^-1 * x_i^-1 * x_j, so the information matrix
// is that of the measurement itself (the g2o file's EDGE_SE2 convention).
//
// Not thread-safe; the owner mutates and solves it from one thread. Solving
// is deterministic: the same graph gives the same poses bit for bit.
#ifndef CARTOMATIC_SHARED_MAPPING_POSE_GRAPH_H_
#define CARTOMATIC_SHARED_MAPPING_POSE_GRAPH_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::mapping {

enum class EdgeKind : uint8_t {
  kOdometry,     // Consecutive keyframes of one trajectory (front-end matching).
  kLoopClosure,  // A keyframe matched against an older submap of its own trajectory.
  kInterRobot,   // A keyframe matched against another robot's submap.
};

enum class RobustLoss : uint8_t { kNone, kHuber, kCauchy };

struct PoseGraphEdge {
  int from = 0;  // Node indices.
  int to = 0;
  Pose2 measurement;                                          // x_from^-1 * x_to as measured.
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // In from's frame (x, y, theta).
  EdgeKind kind = EdgeKind::kOdometry;
  bool robust = false;  // Apply the robust loss (closures).
};

struct PoseGraphOptions {
  int max_iterations = 20;
  double function_tolerance = 1e-9;  // Relative cost decrease that ends the solve.
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 1.0;       // In units of the whitened residual (chi, not chi²).
  double initial_lambda = 1e-4;  // Levenberg–Marquardt damping.
  double step_tolerance = 1e-9;  // Largest pose update (m, rad) that ends the solve.
  // Graduated non-convexity (Blake & Zisserman 1987; Yang et al., RA-L 2020):
  // IRLS with a redescending loss started far from the solution ignores a
  // true closure whose loop has drifted by many sigmas. The first stage uses
  // a scale as large as the largest closure residual (a nearly quadratic,
  // convex loss), each next stage halves it, down to loss_scale; a false
  // closure bends the map in the first stages and is let go in the last.
  // max_iterations applies to each stage.
  bool graduated = true;
};

struct PoseGraphSummary {
  int nodes = 0;
  int edges = 0;
  int iterations = 0;         // Accepted and rejected Levenberg–Marquardt steps.
  int stages = 0;             // Loss scales solved at (graduated non-convexity).
  double initial_cost = 0.0;  // Sum of rho(chi²) before...
  double final_cost = 0.0;    // ...and after.
  double seconds = 0.0;       // Wall time of the solve.
  bool converged = false;     // The relative cost decrease fell below the tolerance.
};

class PoseGraph {
 public:
  // Returns the node's index.
  int AddNode(const Pose2& initial, bool fixed = false);
  // Rejects (InvalidArgument, naming the edge) an edge whose nodes do not
  // exist or are the same node, whose measurement is not finite, or whose
  // information matrix is not symmetric positive definite.
  Status AddEdge(const PoseGraphEdge& edge);
  // Removes edge `edge` (a closure found false); later edges move down by one.
  // REQUIRES: 0 <= edge < edges().size().
  void RemoveEdge(int edge);

  int num_nodes() const { return static_cast<int>(poses_.size()); }
  const std::vector<Pose2>& poses() const { return poses_; }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }
  bool fixed(int node) const { return fixed_[node] != 0; }
  void SetPose(int node, const Pose2& pose) { poses_[node] = pose; }
  void SetFixed(int node, bool fixed) { fixed_[node] = fixed ? 1 : 0; }

  // The whitened squared error e^T Omega e of an edge at the current poses.
  double ChiSquared(int edge) const;
  // The residual e of an edge at the current poses (x, y, theta; see above).
  Eigen::Vector3d Residual(int edge) const;

  PoseGraphSummary Optimize(const PoseGraphOptions& options = {});

 private:
  std::vector<Pose2> poses_;
  std::vector<uint8_t> fixed_;
  std::vector<PoseGraphEdge> edges_;
};

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_POSE_GRAPH_H_
