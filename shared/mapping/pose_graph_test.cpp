#include "shared/mapping/pose_graph.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>
#include <random>

namespace cartomatic::mapping {
namespace {

// A square loop of 4 x 10 steps of 1 m (a 90° turn at each corner).
std::vector<Pose2> SquareLoop() {
  std::vector<Pose2> truth;
  Pose2 p;
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < 10; ++k) {
      truth.push_back(p);
      p = p * Pose2(1.0, 0.0, k == 9 ? std::numbers::pi / 2 : 0.0);
    }
  }
  return truth;
}

Eigen::Matrix3d Information(double sigma_xy, double sigma_theta) {
  return Eigen::Vector3d(1 / (sigma_xy * sigma_xy), 1 / (sigma_xy * sigma_xy),
                         1 / (sigma_theta * sigma_theta))
      .asDiagonal();
}

PoseGraphEdge Edge(int from, int to, const Pose2& measurement = Pose2(),
                   const Eigen::Matrix3d& information = Eigen::Matrix3d::Identity()) {
  PoseGraphEdge e;
  e.from = from;
  e.to = to;
  e.measurement = measurement;
  e.information = information;
  return e;
}

// Odometry edges with noise (fixed seed), nodes at the dead-reckoned poses.
PoseGraph NoisyOdometry(const std::vector<Pose2>& truth, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> xy(0.0, 0.02), th(0.0, 0.01);
  PoseGraph graph;
  graph.AddNode(truth[0], /*fixed=*/true);
  Pose2 chained = truth[0];
  for (size_t k = 1; k < truth.size(); ++k) {
    const Pose2 d = Between(truth[k - 1], truth[k]);
    const Pose2 noisy(d.x() + xy(rng), d.y() + xy(rng), d.theta() + th(rng));
    chained = chained * noisy;
    graph.AddNode(chained);
    const int from = static_cast<int>(k - 1);
    EXPECT_TRUE(graph.AddEdge(Edge(from, from + 1, noisy, Information(0.02, 0.01))).ok());
  }
  return graph;
}

PoseGraphEdge Closure(int from, int to, const Pose2& measurement) {
  PoseGraphEdge e = Edge(from, to, measurement, Information(0.02, 0.01));
  e.kind = EdgeKind::kLoopClosure;
  e.robust = true;
  return e;
}

// How far the loop is open: the error of the last node's pose relative to
// the first.
double ClosingError(const PoseGraph& graph, const std::vector<Pose2>& truth) {
  const int last = graph.num_nodes() - 1;
  const Pose2 est = Between(graph.poses()[last], graph.poses()[0]);
  const Pose2 ref = Between(truth[last], truth[0]);
  return (est.translation() - ref.translation()).norm();
}

double MaxError(const PoseGraph& graph, const std::vector<Pose2>& truth) {
  double worst = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    worst = std::max(worst, (graph.poses()[k].translation() - truth[k].translation()).norm());
  }
  return worst;
}

TEST(PoseGraphTest, OneTrueClosureRemovesTheLoopError) {
  const std::vector<Pose2> truth = SquareLoop();
  PoseGraph graph = NoisyOdometry(truth, 7);
  const int last = graph.num_nodes() - 1;
  const double before = ClosingError(graph, truth);
  ASSERT_TRUE(graph.AddEdge(Closure(last, 0, Between(truth[last], truth[0]))).ok());
  PoseGraph plain = graph;
  const PoseGraphSummary s = graph.Optimize();
  const double after = ClosingError(graph, truth);
  std::printf("loop open by %.3f m -> %.3f m in %d iterations, %d stages; max error %.3f m\n",
              before, after, s.iterations, s.stages, MaxError(graph, truth));
  EXPECT_GT(before, 0.3);  // The noise drifts the loop open...
  EXPECT_LT(after, 0.02);  // ...the closure pulls it shut,
  // and the robust loss gives the least-squares solution (the closure is true).
  plain.Optimize({.loss = RobustLoss::kNone});
  EXPECT_LT(MaxError(graph, truth), MaxError(plain, truth) + 0.01);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_EQ(s.nodes, 40);
  EXPECT_EQ(s.edges, 40);
}

TEST(PoseGraphTest, FalseClosureMovesTheMapLittleAndHasTheLargestChiSquared) {
  const std::vector<Pose2> truth = SquareLoop();
  PoseGraph good = NoisyOdometry(truth, 11);
  const std::vector<std::pair<int, int>> true_pairs = {{39, 0}, {30, 1}, {21, 8}, {35, 4}};
  for (auto [a, b] : true_pairs) {
    ASSERT_TRUE(good.AddEdge(Closure(a, b, Between(truth[a], truth[b]))).ok());
  }
  PoseGraph bad = good;
  // Node 25 "seen" 2 m and 40° away from where it is, against node 5.
  const Pose2 wrong = Between(truth[25], truth[5]) * Pose2(2.0, -1.0, 0.7);
  ASSERT_TRUE(bad.AddEdge(Closure(25, 5, wrong)).ok());
  const int false_edge = static_cast<int>(bad.edges().size()) - 1;
  good.Optimize();
  bad.Optimize();

  double moved = 0.0;
  for (int k = 0; k < good.num_nodes(); ++k) {
    moved = std::max(moved, (good.poses()[k].translation() - bad.poses()[k].translation()).norm());
  }
  std::printf("false closure moved the map by %.3f m\n", moved);
  EXPECT_LT(moved, 0.05);
  EXPECT_LT(ClosingError(bad, truth), 0.02);
  int worst = 0;
  for (int e = 1; e < static_cast<int>(bad.edges().size()); ++e) {
    if (bad.ChiSquared(e) > bad.ChiSquared(worst)) worst = e;
  }
  EXPECT_EQ(worst, false_edge);
  EXPECT_GT(bad.ChiSquared(false_edge), 1000.0);

  // Without the robust loss the same closure bends the map.
  PoseGraph plain = bad;
  plain.Optimize({.loss = RobustLoss::kNone});
  EXPECT_GT(MaxError(plain, truth), MaxError(good, truth) + 0.3);
}

TEST(PoseGraphTest, HuberAlsoResistsTheFalseClosure) {
  const std::vector<Pose2> truth = SquareLoop();
  PoseGraph graph = NoisyOdometry(truth, 11);
  for (auto [a, b] : std::vector<std::pair<int, int>>{{39, 0}, {30, 1}, {21, 8}, {35, 4}}) {
    ASSERT_TRUE(graph.AddEdge(Closure(a, b, Between(truth[a], truth[b]))).ok());
  }
  ASSERT_TRUE(graph.AddEdge(Closure(25, 5, Between(truth[25], truth[5]) * Pose2(2, -1, 0.7))).ok());
  graph.Optimize({.loss = RobustLoss::kHuber, .loss_scale = 1.0});
  EXPECT_LT(ClosingError(graph, truth), 0.05);
}

TEST(PoseGraphTest, SolveIsDeterministic) {
  const std::vector<Pose2> truth = SquareLoop();
  PoseGraph a = NoisyOdometry(truth, 3);
  ASSERT_TRUE(a.AddEdge(Closure(39, 0, Between(truth[39], truth[0]))).ok());
  PoseGraph b = a;
  a.Optimize();
  b.Optimize();
  for (int k = 0; k < a.num_nodes(); ++k) {
    EXPECT_EQ(a.poses()[k].x(), b.poses()[k].x());
    EXPECT_EQ(a.poses()[k].y(), b.poses()[k].y());
    EXPECT_EQ(a.poses()[k].theta(), b.poses()[k].theta());
  }
}

TEST(PoseGraphTest, FixedNodesDoNotMove) {
  const std::vector<Pose2> truth = SquareLoop();
  PoseGraph graph = NoisyOdometry(truth, 5);
  graph.SetFixed(20, true);
  const Pose2 held = graph.poses()[20];
  ASSERT_TRUE(graph.AddEdge(Closure(39, 0, Between(truth[39], truth[0]))).ok());
  graph.Optimize();
  EXPECT_EQ(graph.poses()[0].x(), truth[0].x());
  EXPECT_EQ(graph.poses()[20].x(), held.x());
  EXPECT_EQ(graph.poses()[20].theta(), held.theta());
}

TEST(PoseGraphTest, WithoutAFixedNodeTheFirstHoldsTheGauge) {
  PoseGraph graph;
  graph.AddNode(Pose2(1, 2, 0.3));
  graph.AddNode(Pose2(3, 2, 0.3));
  ASSERT_TRUE(graph.AddEdge(Edge(0, 1, Pose2(1, 0, 0))).ok());
  const PoseGraphSummary s = graph.Optimize();
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(graph.poses()[0].x(), 1.0);
  EXPECT_NEAR(graph.ChiSquared(0), 0.0, 1e-12);
  const Pose2 rel = Between(graph.poses()[0], graph.poses()[1]);
  EXPECT_NEAR(rel.x(), 1.0, 1e-6);
  EXPECT_NEAR(rel.y(), 0.0, 1e-6);
}

TEST(PoseGraphTest, BadEdgesAreRejected) {
  PoseGraph graph;
  graph.AddNode(Pose2());
  graph.AddNode(Pose2(1, 0, 0));
  const Status unknown = graph.AddEdge(Edge(0, 2));
  EXPECT_EQ(unknown.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(unknown.message(), testing::HasSubstr("unknown node"));
  EXPECT_EQ(graph.AddEdge(Edge(-1, 1)).code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(graph.AddEdge(Edge(1, 1)).message(), testing::HasSubstr("itself"));
  Eigen::Matrix3d zero = Eigen::Matrix3d::Zero();
  EXPECT_THAT(graph.AddEdge(Edge(0, 1, Pose2(), zero)).message(),
              testing::HasSubstr("positive definite"));
  Eigen::Matrix3d negative = Eigen::Matrix3d::Identity();
  negative(2, 2) = -1.0;
  EXPECT_FALSE(graph.AddEdge(Edge(0, 1, Pose2(), negative)).ok());
  Eigen::Matrix3d asymmetric = Eigen::Matrix3d::Identity();
  asymmetric(0, 1) = 0.5;
  EXPECT_FALSE(graph.AddEdge(Edge(0, 1, Pose2(), asymmetric)).ok());
  EXPECT_FALSE(graph.AddEdge(Edge(0, 1, Pose2(NAN, 0, 0))).ok());
  EXPECT_TRUE(graph.edges().empty());
}

TEST(PoseGraphTest, RemoveEdgeKeepsTheOthersInOrder) {
  PoseGraph graph;
  for (int k = 0; k < 4; ++k) graph.AddNode(Pose2(k, 0, 0));
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(graph.AddEdge(Edge(k, k + 1)).ok());
  graph.RemoveEdge(1);
  ASSERT_EQ(graph.edges().size(), 2u);
  EXPECT_EQ(graph.edges()[0].from, 0);
  EXPECT_EQ(graph.edges()[1].from, 2);
}

}  // namespace
}  // namespace cartomatic::mapping
