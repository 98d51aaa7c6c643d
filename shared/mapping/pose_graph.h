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
// Cholesky), with rho the identity for trusted edges (front-end odometry) and
// a robust loss (Huber or Cauchy, by iteratively reweighted least squares)
// for loop closures, so that one wrong closure bends the map by little and
// shows as a large residual. Fixed nodes anchor the gauge (the first node of
// a robot whose start pose is known).
//
// Not thread-safe; the owner mutates and solves it from one thread. Solving
// is deterministic: the same graph gives the same poses bit for bit.
#ifndef CARTOMATIC_SHARED_MAPPING_POSE_GRAPH_H_
#define CARTOMATIC_SHARED_MAPPING_POSE_GRAPH_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "shared/core/pose2.h"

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
};

struct PoseGraphSummary {
  int nodes = 0;
  int edges = 0;
  int iterations = 0;
  double initial_cost = 0.0;  // Sum of rho(chi²) before...
  double final_cost = 0.0;    // ...and after.
  double seconds = 0.0;       // Wall time of the solve.
  bool converged = false;
};

class PoseGraph {
 public:
  // Returns the node's index.
  int AddNode(const Pose2& initial, bool fixed = false);
  // REQUIRES: both nodes exist and differ.
  void AddEdge(const PoseGraphEdge& edge);

  int num_nodes() const { return static_cast<int>(poses_.size()); }
  const std::vector<Pose2>& poses() const { return poses_; }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }
  bool fixed(int node) const { return fixed_[node] != 0; }
  void SetPose(int node, const Pose2& pose) { poses_[node] = pose; }

  // The whitened squared error e^T Omega e of an edge at the current poses.
  double ChiSquared(int edge) const;

  PoseGraphSummary Optimize(const PoseGraphOptions& options = {});

 private:
  std::vector<Pose2> poses_;
  std::vector<uint8_t> fixed_;
  std::vector<PoseGraphEdge> edges_;
};

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_POSE_GRAPH_H_
