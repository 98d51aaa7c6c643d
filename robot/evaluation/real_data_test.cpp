// The metric on the real benchmark logs (../shared/data/slam; skipped when the
// data is missing).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "robot/evaluation/reference_relations.h"
#include "robot/evaluation/relation_metric.h"
#include "shared/io/carmen_log.h"
#include "shared/io/relations_file.h"
#include "shared/io/trajectory_file.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::evaluation {
namespace {

using ::cartomatic::testing::IsOk;

// The FLASER poses of a log: corrected poses in intel-corrected.log.gz, raw
// odometry in mit-csail.clf.
std::vector<TimedPose> LogPoses(const std::string& path) {
  const Result<io::CarmenLog> log = io::ReadCarmenLog(path);
  EXPECT_THAT(log, IsOk());
  std::vector<TimedPose> poses;
  if (!log.ok()) return poses;
  for (const io::LogScan& scan : log->scans)
    poses.push_back({.t = scan.timestamp, .pose = scan.pose});
  return poses;
}

void Print(const char* name, const ErrorStats& s) {
  std::printf("  %-6s N %4zu  trans %.4f +- %.4f (max %.4f) m  rot %.3f +- %.3f (max %.3f) deg\n",
              name, s.n, s.translation_m.mean, s.translation_m.std, s.translation_m.max,
              s.rotation_deg.mean, s.rotation_deg.std, s.rotation_deg.max);
}

TEST(RealDataTest, IntelReferenceRelationsAreAboutDApartAndTheReferenceScoresZero) {
  CARTO_REQUIRE_DATA_FILE(path, "slam/intel-corrected.log.gz");
  const std::vector<TimedPose> reference = LogPoses(path);
  ASSERT_EQ(reference.size(), 910u);
  const std::vector<double> s = PathLengths(reference);
  double max_step = 0.0;
  for (size_t k = 1; k < s.size(); ++k) max_step = std::max(max_step, s[k] - s[k - 1]);

  for (double d : kReferenceDistances) {
    const std::vector<Relation> relations = RelationsFromReference(reference, d);
    // Every pose but those in the last d metres of the ~500 m path gets one.
    EXPECT_GT(relations.size(), 850u) << d;
    double path_sum = 0.0;
    double straight_sum = 0.0;
    size_t i = 0;
    for (const Relation& r : relations) {
      while (reference[i].t != r.t1) ++i;  // Relations come in the order of i.
      size_t j = i + 1;
      while (reference[j].t != r.t2) ++j;
      const double along = s[j] - s[i];
      EXPECT_LE(std::abs(along - d), 0.5 * max_step + 1e-9);
      path_sum += along;
      straight_sum += r.delta.translation().norm();
    }
    const double n = static_cast<double>(relations.size());
    EXPECT_NEAR(path_sum / n, d, 0.1 * d) << d;  // "About d apart" along the path...
    EXPECT_GT(straight_sum / n, 0.6 * d) << d;   // ...not all of it round corners.
    EXPECT_LE(straight_sum / n, path_sum / n + 1e-9) << d;

    const RelationErrors result = Evaluate(reference, relations);
    EXPECT_TRUE(result.unmatched.empty());
    EXPECT_EQ(result.all.n, relations.size());
    EXPECT_LT(result.all.translation_m.max, 1e-9);
    EXPECT_LT(result.all.rotation_deg.max, 1e-9);
    std::printf("intel d = %.0f m: %zu relations, mean path %.3f m, mean straight %.3f m\n", d,
                relations.size(), path_sum / n, straight_sum / n);
  }
}

// The odometry baseline: the raw CSAIL log's FLASER poses are wheel odometry.
// Every official relation must find its scans (the timestamps are the log's),
// and odometry must be clearly worse than SLAM (published: scan matching
// 0.106 m, GMapping 0.049 m, graph SLAM 0.004 m).
TEST(RealDataTest, CsailOdometryBaseline) {
  CARTO_REQUIRE_DATA_FILE(log_path, "slam/mit-csail.clf");
  CARTO_REQUIRE_DATA_FILE(relations_path, "slam/mit-csail.relations");
  const std::vector<TimedPose> odometry = LogPoses(log_path);
  ASSERT_EQ(odometry.size(), 1988u);
  const Result<std::vector<io::RelationRecord>> records = io::ReadRelations(relations_path);
  ASSERT_THAT(records, IsOk());
  std::vector<Relation> relations;
  for (const io::RelationRecord& r : *records) {
    relations.push_back({.t1 = r.t1, .t2 = r.t2, .delta = r.delta});
  }
  const RelationErrors result = Evaluate(odometry, relations);
  EXPECT_TRUE(result.unmatched.empty());
  EXPECT_EQ(result.all.n, 1172u);
  EXPECT_EQ(result.local.n + result.loop.n, 1172u);
  EXPECT_GT(result.loop.n, 100u);
  EXPECT_GT(result.all.translation_m.mean, 0.1);
  EXPECT_GT(result.loop.translation_m.mean, result.local.translation_m.mean);
  std::printf("CSAIL odometry vs mit-csail.relations:\n");
  Print("all", result.all);
  Print("local", result.local);
  Print("loop", result.loop);

  // Through the trajectory file (what `cartomatic slam` writes): same figures.
  std::vector<io::TrajectoryPose> file_poses;
  for (const TimedPose& p : odometry) file_poses.push_back({.timestamp = p.t, .pose = p.pose});
  const std::string path = ::cartomatic::testing::TempDir() + "/odometry.txt";
  ASSERT_THAT(io::WriteTrajectory(path, file_poses), IsOk());
  const Result<std::vector<io::TrajectoryPose>> read = io::ReadTrajectory(path);
  ASSERT_THAT(read, IsOk());
  std::vector<TimedPose> reread;
  for (const io::TrajectoryPose& p : *read) reread.push_back({.t = p.timestamp, .pose = p.pose});
  const RelationErrors again = Evaluate(reread, relations);
  EXPECT_TRUE(again.unmatched.empty());
  EXPECT_NEAR(again.all.translation_m.mean, result.all.translation_m.mean, 1e-9);
  EXPECT_NEAR(again.all.rotation_deg.mean, result.all.rotation_deg.mean, 1e-7);
}

}  // namespace
}  // namespace cartomatic::evaluation
