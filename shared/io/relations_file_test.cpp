#include "shared/io/relations_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

TEST(RelationsFileTest, ParsesTheBenchmarkFormat) {
  // The first two lines of mit-csail.relations (note the double space), a
  // comment, a blank line and a tab.
  const Result<std::vector<RelationRecord>> read = ParseRelations(
      "1134864645.90321 1134864646.32420 0.31293 0.02935 0.00000  0.00000 0.00000 0.24198\n"
      "# a comment\n"
      "\n"
      "1134864648.67354\t1134864649.10218 0.31166 0.01278 0.00000  0.00000 0.00000 -3.3\r\n",
      "r.relations");
  ASSERT_THAT(read, IsOk());
  ASSERT_EQ(read->size(), 2u);
  const RelationRecord& a = (*read)[0];
  EXPECT_DOUBLE_EQ(a.t1, 1134864645.90321);
  EXPECT_DOUBLE_EQ(a.t2, 1134864646.32420);
  EXPECT_THAT(a.delta, IsNearly(Pose2(0.31293, 0.02935, 0.24198), 1e-15));
  EXPECT_EQ(a.line, 1u);
  EXPECT_EQ((*read)[1].line, 4u);
  EXPECT_THAT((*read)[1].delta, IsNearly(Pose2(0.31166, 0.01278, -3.3), 1e-12));
  EXPECT_THAT(*ParseRelations("", "r"), IsEmpty());
}

TEST(RelationsFileTest, ZIsIgnoredRollAndPitchMustBeZero) {
  const Result<std::vector<RelationRecord>> z = ParseRelations("1 2 0.5 0 0.2 0 0 0\n", "r");
  ASSERT_THAT(z, IsOk());
  EXPECT_THAT(z->at(0).delta, IsNearly(Pose2(0.5, 0, 0), 1e-15));
  EXPECT_THAT(
      ParseRelations("1 2 0 0 0 0\t0.1 0\n", "r.rel"),
      StatusIs(StatusCode::kOutOfRange,
               AllOf(HasSubstr("r.rel:1:"), HasSubstr("field 'pitch'"), HasSubstr("planar"))));
  EXPECT_THAT(ParseRelations("1 2 0 0 0 -0.00001 0 0\n", "r.rel"),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("field 'roll'")));
  EXPECT_THAT(ParseRelations("1 2 0 0 0 -0.00000 0 0\n", "r.rel"), IsOk());
}

TEST(RelationsFileTest, ErrorsNameFileLineAndField) {
  EXPECT_THAT(
      ParseRelations("1 2 0 0 0 0 0 0\n1 2 0 0 0 0 0\n", "r.rel"),
      StatusIs(StatusCode::kDataLoss,
               AllOf(HasSubstr("r.rel:2:"), HasSubstr("expected 8 fields"), HasSubstr("got 7"))));
  EXPECT_THAT(ParseRelations("1 2 0 0 0 0 0 0 9\n", "r.rel"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("got 9")));
  EXPECT_THAT(ParseRelations("\n\n1 2 0.3 0,1 0 0 0 0\n", "r.rel"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("r.rel:3:"), HasSubstr("field 'y'"),
                                                    HasSubstr("not a number: '0,1'"))));
  EXPECT_THAT(
      ParseRelations("1 inf 0 0 0 0 0 0\n", "r.rel"),
      StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("field 't2'"), HasSubstr("not finite"))));
  EXPECT_THAT(ParseRelations("1 2 0 0 0 0 0 yaw\n", "r.rel"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("field 'yaw'")));
  EXPECT_THAT(ReadRelations(::cartomatic::testing::TempDir() + "/none.relations"),
              StatusIs(StatusCode::kNotFound, HasSubstr("none.relations")));
}

TEST(RelationsFileTest, ReadsTheMitCsailRelations) {
  CARTO_REQUIRE_DATA_FILE(path, "slam/mit-csail.relations");
  const Result<std::vector<RelationRecord>> read = ReadRelations(path);
  ASSERT_THAT(read, IsOk());
  ASSERT_EQ(read->size(), 1172u);
  EXPECT_EQ(read->back().line, 1172u);
  // The log spans 424 s from 1134864629.9: every time lies inside it.
  for (const RelationRecord& r : *read) {
    EXPECT_GT(r.t1, 1134864629.0);
    EXPECT_LT(r.t2, 1134865060.0);
    EXPECT_LT(r.delta.translation().norm(), 50.0);
  }
  // The last line: 1134864686.65618 1134865034.47520 0.69012 0.56141 ... -0.57907.
  EXPECT_THAT(read->back().delta, IsNearly(Pose2(0.69012, 0.56141, -0.57907), 1e-12));
}

}  // namespace
}  // namespace cartomatic::io
