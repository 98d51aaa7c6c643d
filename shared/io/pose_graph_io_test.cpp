#include "shared/io/pose_graph_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "shared/io/io_test_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::io::testing::ReadAll;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

mapping::PoseGraph SmallGraph() {
  mapping::PoseGraph g;
  g.AddNode(Pose2(0, 0, 0), /*fixed=*/true);
  g.AddNode(Pose2(1.0, 0.1 + 0.2, 0.5));
  g.AddNode(Pose2(2.0, -1e-7, -3.0));
  mapping::PoseGraphEdge e;
  e.from = 0;
  e.to = 1;
  e.measurement = Pose2(1, 0.3, 0.5);
  e.information << 400, 1, 2, 1, 300, 3, 2, 3, 900;
  EXPECT_TRUE(g.AddEdge(e).ok());
  e.from = 1;
  e.to = 2;
  EXPECT_TRUE(g.AddEdge(e).ok());
  e.from = 2;
  e.to = 0;
  e.kind = mapping::EdgeKind::kLoopClosure;
  e.robust = true;
  EXPECT_TRUE(g.AddEdge(e).ok());
  return g;
}

TEST(PoseGraphIoTest, RoundTripIsExact) {
  const mapping::PoseGraph g = SmallGraph();
  const std::string path = ::cartomatic::testing::TempDir() + "/graph.g2o";
  ASSERT_THAT(WriteG2o(path, g), IsOk());
  const std::string text = ReadAll(path);
  EXPECT_THAT(text, HasSubstr("VERTEX_SE2 1 1 0.30000000000000004 0.5\n"));
  EXPECT_THAT(text, HasSubstr("EDGE_SE2 0 1 1 0.3 0.5 400 1 2 300 3 900\n"));
  EXPECT_THAT(text, HasSubstr("FIX 0\n"));
  const Result<mapping::PoseGraph> back = ReadG2o(path);
  ASSERT_THAT(back.status(), IsOk());
  ASSERT_EQ(back->num_nodes(), 3);
  ASSERT_EQ(back->edges().size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(back->poses()[k].x(), g.poses()[k].x());
    EXPECT_EQ(back->poses()[k].y(), g.poses()[k].y());
    EXPECT_EQ(back->poses()[k].theta(), g.poses()[k].theta());
    EXPECT_EQ(back->fixed(k), g.fixed(k));
    EXPECT_EQ(back->edges()[k].information, g.edges()[k].information);
    EXPECT_EQ(back->edges()[k].robust, g.edges()[k].robust);  // Non-consecutive: closure.
  }
}

TEST(PoseGraphIoTest, SparseVertexIdsMapToIndicesInOrder) {
  const Result<mapping::PoseGraph> g = ParseG2o(
      "# a comment\nVERTEX_SE2 10 0 0 0\nVERTEX_SE2 7 1 0 0\n"
      "EDGE_SE2 10 7 1 0 0 1 0 0 1 0 1\nFIX 10\n",
      "mem");
  ASSERT_THAT(g.status(), IsOk());
  ASSERT_EQ(g->num_nodes(), 2);
  EXPECT_TRUE(g->fixed(0));
  EXPECT_EQ(g->poses()[1].x(), 1.0);
  EXPECT_EQ(g->edges()[0].from, 0);
  EXPECT_EQ(g->edges()[0].to, 1);
}

TEST(PoseGraphIoTest, BadFilesAreErrorsNamingTheLine) {
  EXPECT_THAT(ParseG2o("VERTEX_SE2 0 0 0\n", "g").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("g:1: VERTEX_SE2: expected 5 fields")));
  EXPECT_THAT(ParseG2o("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "g").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("g:2: edge of unknown vertex 1")));
  EXPECT_THAT(
      ParseG2o("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\n"
               "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 -1\n",
               "g")
          .status(),
      StatusIs(StatusCode::kDataLoss, HasSubstr("g:3: pose graph edge 0 -> 1: information")));
  EXPECT_THAT(ParseG2o("VERTEX_SE2 0 0 nan 0\n", "g").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("not a finite number")));
  EXPECT_THAT(ParseG2o("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 0 0 0\n", "g").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("vertex 0 defined twice")));
  EXPECT_THAT(ParseG2o("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n", "g").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("unsupported g2o element")));
  EXPECT_THAT(ParseG2o("FIX 3\n", "g").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("FIX of unknown vertex 3")));
  EXPECT_THAT(ReadG2o("/nonexistent/graph.g2o").status(),
              StatusIs(StatusCode::kNotFound, ::testing::_));
}

}  // namespace
}  // namespace cartomatic::io
