// Sparse pose adjustment (Konolige et al., IROS 2010): Levenberg–Marquardt
// on the normal equations H dx = -g of the linearised residuals, H assembled
// from 3 x 3 blocks in edge order (so the solve is deterministic), factorised
// by Eigen's SimplicialLDLT. The symbolic analysis is done once per solve:
// the pattern of H does not change between iterations (every diagonal block is
// always present), only its values and the damping.
#include "shared/mapping/pose_graph.h"

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <chrono>
#include <cmath>
#include <string>

namespace cartomatic::mapping {
namespace {

// rho(s) and its derivative w = rho'(s), the IRLS weight, for s = chi².
struct Robust {
  double rho;
  double weight;
};

Robust Evaluate(RobustLoss loss, double scale, double s) {
  const double c2 = scale * scale;
  switch (loss) {
    case RobustLoss::kNone:
      break;
    case RobustLoss::kHuber:
      if (s <= c2) return {s, 1.0};
      {
        const double r = std::sqrt(s);
        return {2.0 * scale * r - c2, scale / r};
      }
    case RobustLoss::kCauchy:
      return {c2 * std::log1p(s / c2), 1.0 / (1.0 + s / c2)};
  }
  return {s, 1.0};
}

// The residual and, when asked, its Jacobians with respect to (x, y, theta) of
// the two nodes.
Eigen::Vector3d EdgeResidual(const Pose2& xi, const Pose2& xj, const Pose2& z,
                             Eigen::Matrix3d* ji = nullptr, Eigen::Matrix3d* jj = nullptr) {
  const double ci = xi.cos_theta(), si = xi.sin_theta();
  const double cz = z.cos_theta(), sz = z.sin_theta();
  const Eigen::Vector2d dt = xj.translation() - xi.translation();
  // R_i^T dt and its derivative in theta_i.
  const Eigen::Vector2d local(ci * dt.x() + si * dt.y(), -si * dt.x() + ci * dt.y());
  const Eigen::Vector2d dlocal(-si * dt.x() + ci * dt.y(), -ci * dt.x() - si * dt.y());
  Eigen::Matrix2d rzt;
  rzt << cz, sz, -sz, cz;
  Eigen::Matrix2d rit;
  rit << ci, si, -si, ci;
  const Eigen::Vector2d et = rzt * (local - z.translation());
  Eigen::Vector3d e(et.x(), et.y(), NormalizeAngle(xj.theta() - xi.theta() - z.theta()));
  if (ji != nullptr) {
    const Eigen::Matrix2d a = rzt * rit;
    ji->setZero();
    ji->topLeftCorner<2, 2>() = -a;
    ji->block<2, 1>(0, 2) = rzt * dlocal;
    (*ji)(2, 2) = -1.0;
    jj->setZero();
    jj->topLeftCorner<2, 2>() = a;
    (*jj)(2, 2) = 1.0;
  }
  return e;
}

bool IsPositiveDefinite(const Eigen::Matrix3d& m) {
  if (!m.allFinite() || !m.isApprox(m.transpose(), 1e-9)) return false;
  Eigen::LLT<Eigen::Matrix3d> llt(m);
  return llt.info() == Eigen::Success;
}

}  // namespace

int PoseGraph::AddNode(const Pose2& initial, bool fixed) {
  poses_.push_back(initial);
  fixed_.push_back(fixed ? 1 : 0);
  return num_nodes() - 1;
}

Status PoseGraph::AddEdge(const PoseGraphEdge& edge) {
  const std::string name =
      "pose graph edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to);
  if (edge.from < 0 || edge.from >= num_nodes() || edge.to < 0 || edge.to >= num_nodes()) {
    return InvalidArgumentError(name + ": unknown node (the graph has " +
                                std::to_string(num_nodes()) + " nodes)");
  }
  if (edge.from == edge.to) return InvalidArgumentError(name + ": joins a node to itself");
  if (!std::isfinite(edge.measurement.x()) || !std::isfinite(edge.measurement.y()) ||
      !std::isfinite(edge.measurement.theta())) {
    return InvalidArgumentError(name + ": measurement is not finite");
  }
  if (!IsPositiveDefinite(edge.information)) {
    return InvalidArgumentError(name + ": information matrix is not symmetric positive definite");
  }
  edges_.push_back(edge);
  return Status::Ok();
}

void PoseGraph::RemoveEdge(int edge) { edges_.erase(edges_.begin() + edge); }

Eigen::Vector3d PoseGraph::Residual(int edge) const {
  const PoseGraphEdge& e = edges_[edge];
  return EdgeResidual(poses_[e.from], poses_[e.to], e.measurement);
}

double PoseGraph::ChiSquared(int edge) const {
  const Eigen::Vector3d r = Residual(edge);
  return r.dot(edges_[edge].information * r);
}

PoseGraphSummary PoseGraph::Optimize(const PoseGraphOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  PoseGraphSummary summary;
  summary.nodes = num_nodes();
  summary.edges = static_cast<int>(edges_.size());

  // Variable index of each free node (-1: fixed). Without a fixed node the
  // first one holds the gauge.
  std::vector<int> var(poses_.size(), -1);
  bool any_fixed = false;
  for (uint8_t f : fixed_) any_fixed |= f != 0;
  int n = 0;
  for (size_t k = 0; k < poses_.size(); ++k) {
    if (fixed_[k] || (!any_fixed && k == 0)) continue;
    var[k] = n++;
  }

  auto cost_of = [&](const std::vector<Pose2>& poses, double scale) {
    double cost = 0.0;
    for (const PoseGraphEdge& e : edges_) {
      const Eigen::Vector3d r = EdgeResidual(poses[e.from], poses[e.to], e.measurement);
      const double s = r.dot(e.information * r);
      cost += e.robust ? Evaluate(options.loss, scale, s).rho : s;
    }
    return cost;
  };
  summary.initial_cost = summary.final_cost = cost_of(poses_, options.loss_scale);
  if (n == 0 || edges_.empty() || summary.initial_cost <= 0.0) {
    summary.converged = true;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
  }

  const int dim = 3 * n;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(9 * (4 * edges_.size() + n));
  Eigen::SparseMatrix<double> h(dim, dim);
  Eigen::VectorXd g(dim);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  bool analysed = false;
  double lambda = options.initial_lambda;
  std::vector<Pose2> candidate(poses_.size());

  // Graduated non-convexity: the first stage's scale makes every closure's
  // loss nearly quadratic (convex), each next stage halves it down to
  // loss_scale, starting from the previous stage's poses.
  double scale = options.loss_scale;
  if (options.graduated && options.loss != RobustLoss::kNone) {
    for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
      if (edges_[e].robust) scale = std::max(scale, std::sqrt(ChiSquared(e)));
    }
  }
  for (;;) {
    ++summary.stages;
    double cost = cost_of(poses_, scale);
    int stage_iterations = 0;
    bool stage_converged = false;

    // Each iteration is one factorisation: a rejected step raises the damping
    // and re-solves the same linear system.
    bool linearise = true;
    Eigen::VectorXd diagonal;
    while (stage_iterations < options.max_iterations) {
      if (linearise) {
        // Linearise at the current poses, IRLS weights from the current chi².
        triplets.clear();
        g.setZero();
        for (int k = 0; k < dim; ++k) triplets.emplace_back(k, k, 0.0);
        for (const PoseGraphEdge& e : edges_) {
          Eigen::Matrix3d ji, jj;
          const Eigen::Vector3d r =
              EdgeResidual(poses_[e.from], poses_[e.to], e.measurement, &ji, &jj);
          double w = 1.0;
          if (e.robust) {
            w = Evaluate(options.loss, scale, r.dot(e.information * r)).weight;
          }
          const Eigen::Matrix3d omega = w * e.information;
          const Eigen::Matrix3d* jac[2] = {&ji, &jj};
          const int v[2] = {var[e.from], var[e.to]};
          for (int a = 0; a < 2; ++a) {
            if (v[a] < 0) continue;
            const Eigen::Matrix3d jto = jac[a]->transpose() * omega;
            g.segment<3>(3 * v[a]) += jto * r;
            for (int b = 0; b < 2; ++b) {
              if (v[b] < 0) continue;
              const Eigen::Matrix3d block = jto * (*jac[b]);
              for (int rr = 0; rr < 3; ++rr) {
                for (int cc = 0; cc < 3; ++cc) {
                  triplets.emplace_back(3 * v[a] + rr, 3 * v[b] + cc, block(rr, cc));
                }
              }
            }
          }
        }
        h.setFromTriplets(triplets.begin(), triplets.end());
        diagonal = h.diagonal();
        if (!analysed) {
          solver.analyzePattern(h);
          analysed = true;
        }
        linearise = false;
      }
      Eigen::SparseMatrix<double> damped = h;
      for (int k = 0; k < dim; ++k) damped.coeffRef(k, k) += lambda * std::max(diagonal[k], 1e-9);
      solver.factorize(damped);
      ++summary.iterations;
      ++stage_iterations;
      bool better = false;
      if (solver.info() == Eigen::Success) {
        const Eigen::VectorXd dx = solver.solve(-g);
        for (size_t k = 0; k < poses_.size(); ++k) {
          if (var[k] < 0) {
            candidate[k] = poses_[k];
            continue;
          }
          const Eigen::Vector3d d = dx.segment<3>(3 * var[k]);
          candidate[k] = Pose2(poses_[k].translation() + d.head<2>(), poses_[k].theta() + d.z());
        }
        const double new_cost = cost_of(candidate, scale);
        if (new_cost < cost) {
          better = true;
          const double decrease = (cost - new_cost) / std::max(cost, 1e-300);
          poses_.swap(candidate);
          cost = new_cost;
          lambda = std::max(lambda / 10.0, 1e-12);
          linearise = true;
          if (decrease < options.function_tolerance ||
              dx.lpNorm<Eigen::Infinity>() < options.step_tolerance) {
            stage_converged = true;
            break;
          }
        }
      }
      if (!better) {
        lambda *= 10.0;
        if (lambda > 1e10) {
          stage_converged = true;  // No step lowers the cost: at a minimum.
          break;
        }
      }
    }
    summary.converged = stage_converged;
    if (scale <= options.loss_scale) break;
    scale = std::max(options.loss_scale, scale / 2.0);
  }
  summary.final_cost = cost_of(poses_, options.loss_scale);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace cartomatic::mapping
