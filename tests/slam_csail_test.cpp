// Slam-O-matic with loop closure (the default path of `cartomatic slam`,
// robot/slam/graph_slam.h) on the real MIT CSAIL log (Freiburg SLAM benchmark), scored
// with the Kümmerle et al. 2009 metric against the official relations: the CI
// form of the issue 3 benchmark (`cartomatic slam` + `cartomatic eval`), with
// thresholds a little looser than what is measured so that a regression fails.
#include <gmock/gmock.h>

#include "robot/evaluation/relation_metric.h"
#include "robot/slam/graph_slam.h"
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

  slam::GraphSlam slam({}, {});  // Default options: the ones every log gets.
  for (const io::LogScan& scan : log->scans) slam.AddScan(scan.laser);
  slam.Finish();
  const std::vector<Pose2> poses = slam.Trajectory();
  ASSERT_EQ(poses.size(), log->scans.size());
  std::vector<evaluation::TimedPose> trajectory;
  for (size_t k = 0; k < poses.size(); ++k)
    trajectory.push_back({log->scans[k].timestamp, poses[k]});
  const mapping::LoopClosureStats& lc = slam.loop_closure().stats();
  std::printf("CSAIL: %d closures in the graph, %d removed by residual, %lld searches\n",
              lc.closures, lc.rejected_residual, static_cast<long long>(lc.searches));
  EXPECT_GE(lc.closures, 15);  // 2026-12-20: 29.
  std::vector<evaluation::Relation> relations;
  for (const io::RelationRecord& r : *records) relations.push_back({r.t1, r.t2, r.delta});
  const evaluation::RelationErrors e = evaluation::Evaluate(trajectory, relations);

  std::printf("CSAIL: all %.4f m %.3f deg, local %.4f m, loop %.4f m (%zu relations)\n",
              e.all.translation_m.mean, e.all.rotation_deg.mean, e.local.translation_m.mean,
              e.loop.translation_m.mean, e.all.n);
  EXPECT_EQ(e.unmatched.size(), 0u);  // A pose for every scan: every relation is evaluated.
  EXPECT_EQ(e.all.n, 1172u);
  // Measured (docs/benchmarks.md, 2026-12-20): 0.0271 m, 0.325°, local 0.0257 m,
  // loop 0.0388 m (0.0473 without loop closure). Targets (issue 13): 0.020 m,
  // 0.25°, loop 0.025 m. CI thresholds catch regressions, with room for the
  // millimetre-level chaos of sequential matching (docs/slam.md).
  EXPECT_LT(e.all.translation_m.mean, 0.030);
  EXPECT_LT(e.all.rotation_deg.mean, 0.36);
  EXPECT_LT(e.local.translation_m.mean, 0.029);
  EXPECT_LT(e.loop.translation_m.mean, 0.045);
  EXPECT_LT(e.all.translation_m.max, 0.45);
}

}  // namespace
}  // namespace cartomatic
