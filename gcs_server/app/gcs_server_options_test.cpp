#include "gcs_server/app/gcs_server_options.h"

#include <gmock/gmock.h>

#include <algorithm>
#include <set>
#include <string>

#include "shared/testing/matchers.h"

namespace cartomatic::gcs {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

// No flag given on the command line.
bool NoFlag(std::string_view) { return false; }

Result<GcsServerOptions> Apply(std::string_view text, const FlagGiven& given = NoFlag) {
  return ApplyGcsServerConfig(text, "gcs.json", GcsServerOptions(), given);
}

TEST(GcsServerConfigTest, EveryKeySetsItsOption) {
  Result<GcsServerOptions> o = Apply(R"({
    "bind": "0.0.0.0", "port": 9000, "data_dir": "/srv/gcs", "web_root": "/srv/web",
    "domain": 232, "reference_area": 812.5, "in_memory": true, "io_threads": 4,
    "tick_hz": 20, "fleet_hz": 25.5, "batch_window_ms": 50,
    "map_extent": "-10,-5,40,30", "floor_plan": "plan/floor_plan.yaml", "max_map_cells": 4096, "map3d_max_points": 0,
    "object_top_view": true, "no_object_height_gate": true,
    "allow_origin": ["https://app.foxglove.dev", "http://localhost:5173"]})");
  ASSERT_THAT(o, IsOk());
  EXPECT_EQ(o->bind, "0.0.0.0");
  EXPECT_EQ(o->port, 9000);
  EXPECT_EQ(o->data_dir, "/srv/gcs");
  EXPECT_EQ(o->web_root, "/srv/web");
  EXPECT_EQ(o->domain, 232);
  EXPECT_DOUBLE_EQ(o->reference_area, 812.5);
  EXPECT_TRUE(o->in_memory);
  EXPECT_EQ(o->io_threads, 4);
  EXPECT_DOUBLE_EQ(o->tick_hz, 20);
  EXPECT_DOUBLE_EQ(o->fleet_hz, 25.5);
  EXPECT_EQ(o->batch_window_ms, 50);
  EXPECT_EQ(o->map_extent, "-10,-5,40,30");
  EXPECT_EQ(o->floor_plan, "plan/floor_plan.yaml");
  EXPECT_DOUBLE_EQ(o->max_map_cells, 4096);
  EXPECT_DOUBLE_EQ(o->map3d_max_points, 0);
  EXPECT_TRUE(o->object_top_view);
  EXPECT_TRUE(o->no_object_height_gate);
  EXPECT_THAT(o->allow_origins, ElementsAre("https://app.foxglove.dev", "http://localhost:5173"));
  EXPECT_THAT(ValidateGcsServerOptions(*o), IsOk());
}

TEST(GcsServerConfigTest, EmptyObjectKeepsWhatWasGiven) {
  GcsServerOptions base;
  base.port = 1234;
  base.web_root = "web/dist";
  Result<GcsServerOptions> o = ApplyGcsServerConfig("{}", "gcs.json", base, NoFlag);
  ASSERT_THAT(o, IsOk());
  EXPECT_EQ(o->port, 1234);
  EXPECT_EQ(o->web_root, "web/dist");
  EXPECT_EQ(o->bind, "127.0.0.1");
}

TEST(GcsServerConfigTest, FlagsWinOverTheirKeys) {
  GcsServerOptions base;
  base.port = 7000;  // As the flag set it.
  base.allow_origins = {"https://a.example"};
  const std::set<std::string> given = {"--port", "--allow-origin", "--in-memory"};
  std::set<std::string> asked;
  Result<GcsServerOptions> o = ApplyGcsServerConfig(
      R"({"port": 9000, "allow_origin": "https://b.example", "in_memory": true,
          "tick_hz": 5, "data_dir": "d"})",
      "gcs.json", base, [&](std::string_view flag) {
        asked.emplace(flag);
        return given.count(std::string(flag)) > 0;
      });
  ASSERT_THAT(o, IsOk());
  EXPECT_EQ(o->port, 7000);
  EXPECT_THAT(o->allow_origins, ElementsAre("https://a.example"));
  EXPECT_FALSE(o->in_memory);
  EXPECT_DOUBLE_EQ(o->tick_hz, 5);
  EXPECT_EQ(o->data_dir, "d");
  // The keys' flags, '_' as '-'.
  EXPECT_EQ(asked, (std::set<std::string>{"--port", "--allow-origin", "--in-memory", "--tick-hz",
                                          "--data-dir"}));
}

// gcs-server asked CLI11 for "--" + key before knowing the key: an unknown key
// threw CLI::OptionNotFound out of main (std::terminate, exit 134 instead of 2).
TEST(GcsServerConfigTest, UnknownKeyIsRefusedNamingItBeforeAnyFlagLookUp) {
  bool asked = false;
  const FlagGiven given = [&](std::string_view) {
    asked = true;
    return false;
  };
  EXPECT_THAT(Apply(R"({"no_such_key": 1})", given),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("gcs.json"), HasSubstr("unknown key 'no_such_key'"))));
  EXPECT_FALSE(asked);
  // A flag that is no config key is refused too (a config names no other config).
  EXPECT_THAT(Apply(R"({"config": "other.json"})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("unknown key 'config'")));
  EXPECT_THAT(Apply(R"({"data-dir": "x"})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("unknown key 'data-dir'")));
}

TEST(GcsServerConfigTest, WrongTypesNameTheKeyAndTheExpectedType) {
  const struct {
    const char* text;
    const char* message;
  } cases[] = {
      {R"({"bind": 127})", "key 'bind': expected a string"},
      {R"({"data_dir": null})", "key 'data_dir': expected a string"},
      {R"({"map_extent": [0, 0, 1, 1]})", "key 'map_extent': expected a string"},
      {R"({"port": "8080"})", "key 'port': expected an integer"},
      {R"({"port": 8080.0})", "key 'port': expected an integer"},
      {R"({"io_threads": true})", "key 'io_threads': expected an integer"},
      {R"({"tick_hz": "10"})", "key 'tick_hz': expected a number"},
      {R"({"fleet_hz": false})", "key 'fleet_hz': expected a number"},
      {R"({"in_memory": 1})", "key 'in_memory': expected true or false"},
      {R"({"object_top_view": "yes"})", "key 'object_top_view': expected true or false"},
      {R"({"allow_origin": 5})", "key 'allow_origin': expected a string or an array of strings"},
      {R"({"allow_origin": ["https://a.example", 5]})",
       "key 'allow_origin': expected a string or an array of strings"},
  };
  for (const auto& c : cases) {
    EXPECT_THAT(Apply(c.text), StatusIs(StatusCode::kInvalidArgument, HasSubstr(c.message)))
        << c.text;
  }
}

TEST(GcsServerConfigTest, IntegersBeyond32BitsAndDomainsOutOfRangeAreRefused) {
  // 4294975376 = 2^32 + 8080 wrapped to 8080 before harden5.
  EXPECT_THAT(Apply(R"({"port": 4294975376})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("expected an integer within 32")));
  EXPECT_THAT(Apply(R"({"batch_window_ms": -2147483649})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("expected an integer within 32")));
  EXPECT_THAT(Apply(R"({"io_threads": 18446744073709551615})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("expected an integer within 32")));
  EXPECT_THAT(Apply(R"({"domain": -7})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("a DDS domain id in 0..232")));
  EXPECT_THAT(Apply(R"({"domain": 233})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("a DDS domain id in 0..232")));
  EXPECT_THAT(Apply(R"({"domain": 0})"), IsOk());
  EXPECT_THAT(Apply(R"({"port": 2147483647})"), IsOk());  // Fits; the range check refuses it.
}

TEST(GcsServerConfigTest, TextThatIsNoJsonObjectIsRefused) {
  EXPECT_THAT(Apply(""), StatusIs(StatusCode::kInvalidArgument, HasSubstr("not valid JSON")));
  EXPECT_THAT(Apply(R"({"port": 80)"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("gcs.json: not valid JSON")));
  // Beyond a double: a range error inside the JSON parser, not an exception.
  EXPECT_THAT(Apply(R"({"tick_hz": 1e999})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("not valid JSON")));
  EXPECT_THAT(Apply("{\"bind\": \"\xff\xfe\"}"),  // Not UTF-8.
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("not valid JSON")));
  EXPECT_THAT(Apply("[1, 2]"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("not a JSON object")));
  EXPECT_THAT(Apply("\"gcs\""),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("not a JSON object")));
  // Deep nesting: parsed without recursion, refused as a wrong type.
  const std::string deep =
      R"({"bind": )" + std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_THAT(Apply(deep),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("key 'bind': expected a string")));
}

TEST(GcsServerConfigTest, AKeyInAnErrorIsCutShortAndPrintable) {
  const std::string key = "\x1b[31m" + std::string(1000, 'k');
  const Status s =
      Apply("{\"" + std::string("\\u001b[31m") + std::string(1000, 'k') + "\": 1}").status();
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument, HasSubstr("unknown key '?[31mkkk")));
  EXPECT_LT(s.message().size(), 120u);
  EXPECT_THAT(s.message(), Not(HasSubstr(key.substr(0, 5))));
  // A multi-byte character is not cut in two: "é" is two bytes, the 64th and 65th.
  const std::string accented = std::string(63, 'a') + "\xc3\xa9" + "zzz";
  const Status t = Apply("{\"" + accented + "\": 1}").status();
  EXPECT_THAT(t.message(), HasSubstr("'" + std::string(63, 'a') + "...'"));
}

TEST(GcsServerOptionsTest, DefaultsAreValid) {
  EXPECT_THAT(ValidateGcsServerOptions(GcsServerOptions()), IsOk());
}

// fleet_hz was never checked and tick_hz only for > 0: a rate of 0 (fleet) or
// 1e-300 (either) made the loop's period Duration::max() and the main loop's
// next deadline overflow; a negative fleet rate made a busy loop.
TEST(GcsServerOptionsTest, LoopRatesOutsideTheirRangesAreRefused) {
  for (double hz : {0.0, -5.0, 1e-300, 0.0166, 1000.5, 1e300}) {
    GcsServerOptions o;
    o.fleet_hz = hz;
    EXPECT_THAT(ValidateGcsServerOptions(o),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("--fleet-hz must be in")))
        << hz;
  }
  for (double hz : {0.0, -5.0, 1e-300, 0.0166, 100.5}) {
    GcsServerOptions o;
    o.tick_hz = hz;
    EXPECT_THAT(ValidateGcsServerOptions(o),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("--tick-hz must be in")))
        << hz;
  }
  for (double hz : {1.0 / 60, 1000.0}) {
    GcsServerOptions o;
    o.fleet_hz = hz;
    o.tick_hz = std::min(hz, 100.0);
    EXPECT_THAT(ValidateGcsServerOptions(o), IsOk()) << hz;
  }
}

TEST(GcsServerOptionsTest, EveryRangeNamesItsFlag) {
  const struct {
    void (*set)(GcsServerOptions&);
    const char* message;
  } cases[] = {
      {[](GcsServerOptions& o) { o.port = -1; }, "--port must be 0..65535"},
      {[](GcsServerOptions& o) { o.port = 65536; }, "--port must be 0..65535"},
      {[](GcsServerOptions& o) { o.domain = 233; }, "--domain must be 0..232"},
      {[](GcsServerOptions& o) { o.tick_hz = 0; }, "--tick-hz must be in [1/60, 100]"},
      {[](GcsServerOptions& o) { o.tick_hz = 100.5; }, "--tick-hz must be in [1/60, 100]"},
      {[](GcsServerOptions& o) { o.reference_area = -1; }, "--reference-area must be in"},
      {[](GcsServerOptions& o) { o.reference_area = 1e300; }, "--reference-area must be in"},
      {[](GcsServerOptions& o) { o.io_threads = 0; }, "--io-threads must be 1..64"},
      {[](GcsServerOptions& o) { o.io_threads = 65; }, "--io-threads must be 1..64"},
      {[](GcsServerOptions& o) { o.batch_window_ms = 0; }, "--batch-window-ms must be >= 1"},
      {[](GcsServerOptions& o) { o.max_map_cells = 4095; }, "--max-map-cells must be in"},
      {[](GcsServerOptions& o) { o.max_map_cells = 2e9; }, "--max-map-cells must be in"},
      {[](GcsServerOptions& o) { o.map3d_max_points = 1.5; }, "--map3d-max-points must be"},
      {[](GcsServerOptions& o) { o.map3d_max_points = -2; }, "--map3d-max-points must be"},
      {[](GcsServerOptions& o) { o.bind = ""; }, "--bind must not be empty"},
      {[](GcsServerOptions& o) { o.data_dir = ""; }, "--data-dir must not be empty"},
      {[](GcsServerOptions& o) { o.data_dir = std::string("a\0b", 3); },
       "--data-dir must not contain a NUL"},
      {[](GcsServerOptions& o) { o.web_root = std::string("w\0", 2); },
       "--web-root must not contain a NUL"},
      {[](GcsServerOptions& o) { o.allow_origins = {"app.foxglove.dev"}; }, "--allow-origin"},
      {[](GcsServerOptions& o) { o.allow_origins = {"https://a.example/"}; }, "--allow-origin"},
      {[](GcsServerOptions& o) { o.allow_origins = {"https://a.example,https://b"}; },
       "--allow-origin"},
      {[](GcsServerOptions& o) { o.map_extent = "0,0,1"; }, "expected XMIN,YMIN,XMAX,YMAX"},
  };
  for (const auto& c : cases) {
    GcsServerOptions o;
    c.set(o);
    EXPECT_THAT(ValidateGcsServerOptions(o),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr(c.message)))
        << c.message;
  }
}

TEST(GcsServerOptionsTest, MapExtentIsFourOrderedFiniteCoordinatesWithin10Km) {
  Result<mapping::MapExtent> e = ParseMapExtent("-10,-5.5,40,30");
  ASSERT_THAT(e, IsOk());
  EXPECT_DOUBLE_EQ(e->min.x(), -10);
  EXPECT_DOUBLE_EQ(e->min.y(), -5.5);
  EXPECT_DOUBLE_EQ(e->max.x(), 40);
  EXPECT_DOUBLE_EQ(e->max.y(), 30);
  EXPECT_THAT(ParseMapExtent("0,0,1,1,"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("expected XMIN,YMIN,XMAX,YMAX")));
  EXPECT_THAT(ParseMapExtent(std::string("0,0,1,1\0junk", 12)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("expected XMIN,YMIN,XMAX,YMAX")));
  EXPECT_THAT(ParseMapExtent("0,0,inf,1"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("finite and within 10 km")));
  EXPECT_THAT(ParseMapExtent("0,0,10001,1"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("finite and within 10 km")));
  EXPECT_THAT(ParseMapExtent("5,0,1,1"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("XMAX must exceed XMIN")));
}

}  // namespace
}  // namespace cartomatic::gcs
