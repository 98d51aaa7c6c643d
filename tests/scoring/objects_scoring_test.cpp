// The objects' score (issue 16): which entry counts as a true object and which
// as its double must not depend on the order of objects.json.
#include "tests/scoring/objects_scoring.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <vector>

namespace cartomatic::scoring {
namespace {

using nlohmann::json;

sim::WorldObject Table(double x, double y) {
  sim::WorldObject o;
  o.class_name = "table";
  o.position = {x, y};
  o.size = {1.2, 0.8, 0.75};
  return o;
}

json Entry(double x, double y, const char* cls) {
  return {{"position", {x, y}}, {"class", cls},
          {"confirmed", true},  {"footprint", {{"half", {0.6, 0.4}}}},
          {"views", 3},         {"robots", {0}}};
}

TEST(ObjectScoringTest, TheNearestEntryIsTheObjectWhateverTheOrder) {
  const std::vector<sim::WorldObject> truth = {Table(2.0, 3.0)};
  const std::vector<std::vector<Eigen::Vector2d>> viewpoints = {{{0.0, 3.0}, {0.0, 4.0}}};
  // A far entry (0.40 m, a box) listed before the near one (0.05 m, a table).
  const json far_first = {{"objects", {Entry(2.4, 3.0, "box"), Entry(2.05, 3.0, "table")}}};
  const json near_first = {{"objects", {Entry(2.05, 3.0, "table"), Entry(2.4, 3.0, "box")}}};
  for (const json& doc : {far_first, near_first}) {
    const ObjectScore s = ScoreObjects(doc, truth, viewpoints, false);
    EXPECT_EQ(s.real, 1);
    EXPECT_EQ(s.twice, 1);
    EXPECT_EQ(s.spurious, 0);
    EXPECT_NEAR(s.position_error(), 0.05, 1e-9);
    EXPECT_EQ(s.class_right, 1) << "the table entry is the one matched";
  }
}

TEST(ObjectScoringTest, AnEntryFarFromEveryObjectIsSpuriousAndTwoObjectsTwoEntriesAreReal) {
  const std::vector<sim::WorldObject> truth = {Table(2.0, 3.0), Table(6.0, 3.0)};
  const std::vector<std::vector<Eigen::Vector2d>> viewpoints = {{{0.0, 3.0}, {0.0, 4.0}},
                                                                {{4.0, 3.0}, {4.0, 4.0}}};
  const json doc = {
      {"objects", {Entry(2.1, 3.0, "table"), Entry(6.0, 3.2, "table"), Entry(4.0, 8.0, "ball")}}};
  const ObjectScore s = ScoreObjects(doc, truth, viewpoints, false);
  EXPECT_EQ(s.real, 2);
  EXPECT_EQ(s.twice, 0);
  EXPECT_EQ(s.spurious, 1);
  EXPECT_NEAR(s.position_error(), 0.15, 1e-9);
  EXPECT_NEAR(s.precision(), 2.0 / 3.0, 1e-9);
}

}  // namespace
}  // namespace cartomatic::scoring
