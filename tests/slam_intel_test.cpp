// Slam-O-matic on the Intel Research Lab log of corrected keyframes
// (intel-corrected.log.gz: 910 scans 0.55 m and 18° apart on average, up to
// 1.15 m and 36°, 1-14 s apart, no odometry used), scored against relations
// generated from its corrected poses at about 1 m and 5 m of path
// (robot/evaluation/reference_relations.h): the CI form of the issue 13 target
// (`cartomatic slam` + `cartomatic eval --reference`). The front end's
// recovery (the correlative search, docs/slam.md) is what makes this log work
// at all; the thresholds sit a little above what is measured.
#include <gmock/gmock.h>

#include "robot/evaluation/reference_relations.h"
#include "robot/evaluation/relation_metric.h"
#include "robot/slam/slam_o_matic.h"
#include "shared/io/carmen_log.h"
#include "shared/testing/test_data.h"

namespace cartomatic {
namespace {

TEST(SlamIntelTest, OdometryFreeDefaultOptionsFollowTheCorrectedKeyframes) {
  CARTO_REQUIRE_DATA_FILE(log_path, "slam/intel-corrected.log.gz");
  const Result<io::CarmenLog> log = io::ReadCarmenLog(log_path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  ASSERT_EQ(log->scans.size(), 910u);

  slam::SlamOMatic slam;  // Default options: the ones every log gets.
  std::vector<evaluation::TimedPose> trajectory, reference;
  int searched = 0;
  for (const io::LogScan& scan : log->scans) {
    const slam::SlamUpdate u = slam.AddScan(scan.laser);
    searched += u.recovery.searched;
    trajectory.push_back({scan.timestamp, u.pose});
    reference.push_back({scan.timestamp, scan.pose});
  }
  const evaluation::RelationErrors near =
      evaluation::Evaluate(trajectory, evaluation::RelationsFromReference(reference, 1.0));
  const evaluation::RelationErrors far =
      evaluation::Evaluate(trajectory, evaluation::RelationsFromReference(reference, 5.0));
  std::printf("Intel: 1 m pairs %.4f m %.3f deg (max %.3f m), 5 m pairs %.4f m, %d searched\n",
              near.all.translation_m.mean, near.all.rotation_deg.mean, near.all.translation_m.max,
              far.all.translation_m.mean, searched);
  EXPECT_EQ(near.unmatched.size(), 0u);
  // Every scan but the first comes more than 0.5 s after the previous one (or
  // before it): the prediction is unreliable, the search runs.
  EXPECT_GE(searched, 880);  // 894 on 2026-12-20 (scans 1-14 s apart).
  // Measured (docs/benchmarks.md, 2026-12-20): 0.1170 m on 1 m pairs, 0.4877 m
  // on 5 m pairs here, 0.1154 / 0.4471 m by `cartomatic slam` (before the recovery: 3.28 m / 7.13
  // m). Targets 0.05 / 0.10 m over all pairs are not met yet (docs/slam.md "Recovery").
  EXPECT_LT(near.all.translation_m.mean, 0.14);
  EXPECT_LT(far.all.translation_m.mean, 0.55);
}

}  // namespace
}  // namespace cartomatic
