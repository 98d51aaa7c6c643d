// Slam-O-matic on the real MIT CSAIL log (Freiburg SLAM benchmark), scored
// with the Kümmerle et al. 2009 metric against the official relations: the CI
// form of the issue 3 benchmark (`cartomatic slam` + `cartomatic eval`), with
// thresholds a little looser than what is measured so that a regression fails.
#include <gmock/gmock.h>

#include "robot/evaluation/relation_metric.h"
#include "robot/slam/graph_slam.h"
#include "robot/slam/slam_o_matic.h"
#include "shared/io/carmen_log.h"
#include "shared/io/relations_file.h"
#include "shared/testing/test_data.h"

namespace cartomatic {
namespace {

TEST(SlamCsailTest, OdometryFreeDefaultOptionsScoreOnOfficialRelations) {
  CARTO_REQUIRE_DATA_FILE(log_path, "slam/mit-csail.clf");
  CARTO_REQUIRE_DATA_FILE(relations_path, "slam/mit-csail.relations");
  const Result<io::CarmenLog> log = io::ReadCarmenLog(log_path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  const Result<std::vector<io::RelationRecord>> records = io::ReadRelations(relations_path);
  ASSERT_TRUE(records.ok()) << records.status().ToString();

  slam::SlamOMatic slam;  // Default options: the ones every log gets.
  std::vector<evaluation::TimedPose> trajectory;
  for (const io::LogScan& scan : log->scans) {
    trajectory.push_back({scan.timestamp, slam.AddScan(scan.laser).pose});
  }
  std::vector<evaluation::Relation> relations;
  for (const io::RelationRecord& r : *records) relations.push_back({r.t1, r.t2, r.delta});
  const evaluation::RelationErrors e = evaluation::Evaluate(trajectory, relations);

  std::printf("CSAIL: all %.4f m %.3f deg, local %.4f m, loop %.4f m (%zu relations)\n",
              e.all.translation_m.mean, e.all.rotation_deg.mean, e.local.translation_m.mean,
              e.loop.translation_m.mean, e.all.n);
  EXPECT_EQ(e.unmatched.size(), 0u);  // A pose for every scan: every relation is evaluated.
  EXPECT_EQ(e.all.n, 1172u);
  // Measured (docs/benchmarks.md): 0.0281 m, 0.320°, local 0.0258 m, loop 0.047 m.
  // Targets: 0.025 m, 0.30°, loop 0.035 m. CI thresholds catch regressions, with
  // room for the millimetre-level chaos of sequential matching (docs/slam.md).
  EXPECT_LT(e.all.translation_m.mean, 0.032);
  EXPECT_LT(e.all.rotation_deg.mean, 0.36);
  EXPECT_LT(e.local.translation_m.mean, 0.029);
  EXPECT_LT(e.loop.translation_m.mean, 0.060);
  EXPECT_LT(e.all.translation_m.max, 0.50);
}

// `cartomatic slam`'s default pipeline: the front end, loop closure on the
// pose graph, the final optimisation and the point-to-line refinement of
// every scan (docs/slam.md "Refinement").
TEST(SlamCsailTest, GraphSlamWithRefinementScoresOnOfficialRelations) {
  CARTO_REQUIRE_DATA_FILE(log_path, "slam/mit-csail.clf");
  CARTO_REQUIRE_DATA_FILE(relations_path, "slam/mit-csail.relations");
  const Result<io::CarmenLog> log = io::ReadCarmenLog(log_path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  const Result<std::vector<io::RelationRecord>> records = io::ReadRelations(relations_path);
  ASSERT_TRUE(records.ok()) << records.status().ToString();

  slam::GraphSlam slam({}, {});
  for (const io::LogScan& scan : log->scans) slam.AddScan(scan.laser);
  slam.Finish();
  const std::vector<Pose2> poses = slam.Trajectory();
  ASSERT_EQ(poses.size(), log->scans.size());
  std::vector<evaluation::TimedPose> trajectory;
  for (size_t k = 0; k < poses.size(); ++k)
    trajectory.push_back({log->scans[k].timestamp, poses[k]});
  std::vector<evaluation::Relation> relations;
  for (const io::RelationRecord& r : *records) relations.push_back({r.t1, r.t2, r.delta});
  const evaluation::RelationErrors e = evaluation::Evaluate(trajectory, relations);

  std::printf("CSAIL graph: all %.4f m %.3f deg, local %.4f m, loop %.4f m; refined %d of %d\n",
              e.all.translation_m.mean, e.all.rotation_deg.mean, e.local.translation_m.mean,
              e.loop.translation_m.mean, slam.refinement_stats().accepted,
              slam.refinement_stats().scans);
  EXPECT_EQ(e.all.n, 1172u);
  EXPECT_GT(slam.loop_closure().stats().closures, 20);
  EXPECT_EQ(slam.refinement_stats().scans, static_cast<int>(poses.size()));
  EXPECT_GT(slam.refinement_stats().accepted, 0.95 * poses.size());
  // The output map is rebuilt from the refined keyframes: it covers what the
  // front end's map covers.
  ASSERT_TRUE(slam.final_map().has_value());
  const Grid2D<uint8_t> rebuilt = slam.final_map()->Encode(),
                        front = slam.front_end().grid().Encode();
  auto known = [](const Grid2D<uint8_t>& g) {
    int64_t n = 0;
    for (int j = 0; j < g.height(); ++j) {
      for (int i = 0; i < g.width(); ++i) n += g.at(i, j) != kUnknownCell;
    }
    return n;
  };
  EXPECT_NEAR(static_cast<double>(known(rebuilt)) / known(front), 1.0, 0.05);
  // Measured (docs/benchmarks.md, "Final refinement"): 0.0262 m, 0.314°, local
  // 0.0251 m, loop 0.0352 m. Targets 0.020 m, 0.25°, loop 0.025 m: missed.
  EXPECT_LT(e.all.translation_m.mean, 0.0285);
  EXPECT_LT(e.all.rotation_deg.mean, 0.345);
  EXPECT_LT(e.local.translation_m.mean, 0.027);
  EXPECT_LT(e.loop.translation_m.mean, 0.040);
}

}  // namespace
}  // namespace cartomatic
