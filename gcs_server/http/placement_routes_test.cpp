// Issue 17 §6: the start dialog's routes (docs/api.md "Placement") — the
// request's validation, its auth and Origin rules, and the launcher's answer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/testing/fake_backend.h"

namespace cartomatic::gcs {
namespace {

using json = nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";

class PlacementRoutesTest : public ::testing::Test {
 protected:
  using Headers = std::vector<std::pair<std::string, std::string>>;

  HttpResponse Call(http::verb method, const std::string& target, const std::string& body,
                    const Headers& headers) {
    return testing::CallHandler({backend_, auth_, options_, "test-peer"}, method, target, body,
                                headers);
  }
  static Headers Json() {
    return {{"Authorization", std::string("Bearer ") + kToken},
            {"Content-Type", "application/json"}};
  }
  HttpResponse Post(const std::string& target, const std::string& body) {
    return Call(http::verb::post, target, body, Json());
  }
  HttpResponse Get(const std::string& target) {
    return Call(http::verb::get, target, "", {{"Authorization", std::string("Bearer ") + kToken}});
  }
  static json Body(const HttpResponse& r) { return json::parse(r.body()); }
  static std::string Message(const HttpResponse& r) {
    return Body(r)["error"]["message"].get<std::string>();
  }

  testing::FakeBackend backend_;
  Authenticator auth_{kToken};
  HandlerOptions options_;
};

TEST_F(PlacementRoutesTest, BadRequestsAre400NamingTheFieldAndReachNoBackend) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"y": 2})", "field 'x': missing"},
      {R"({"x": 1})", "field 'y': missing"},
      {R"({"x": "1", "y": 2})", "field 'x': must be a finite number (m)"},
      {R"({"x": 1, "y": null})", "field 'y': must be a finite number (m)"},
      {R"({"x": 1, "y": 2, "theta": "north"})", "field 'theta': must be a finite number"},
      {R"({"x": 1, "y": 2, "robots": 3})", "field 'robots': unknown (expected x, y, theta)"},
      {R"({"x": 1e999, "y": 2})", "malformed JSON"},
  };
  for (const auto& [body, message] : cases) {
    SCOPED_TRACE(body);
    const HttpResponse r = Post("/api/v1/placement", body);
    EXPECT_EQ(r.result(), http::status::bad_request);
    EXPECT_EQ(Body(r)["error"]["code"], "INVALID_ARGUMENT");
    EXPECT_THAT(Message(r), HasSubstr(message));
  }
  EXPECT_TRUE(backend_.calls().empty());
}

TEST_F(PlacementRoutesTest, NeedsCredentialsAndTheSiteOwnOrigin) {
  EXPECT_EQ(Call(http::verb::post, "/api/v1/placement", R"({"x": 1, "y": 2})",
                 {{"Content-Type", "application/json"}})
                .result(),
            http::status::unauthorized);
  EXPECT_EQ(Call(http::verb::get, "/api/v1/placement", "", {}).result(),
            http::status::unauthorized);
  EXPECT_EQ(Call(http::verb::get, "/api/v1/floor_plan.png", "", {}).result(),
            http::status::unauthorized);
  Headers evil = Json();
  evil.emplace_back("Origin", "http://evil.example");
  EXPECT_EQ(Call(http::verb::post, "/api/v1/placement", R"({"x": 1, "y": 2})", evil).result(),
            http::status::forbidden);
  EXPECT_TRUE(backend_.calls().empty());
}

TEST_F(PlacementRoutesTest, PlacesThenTakesTheLaunchersAnswer) {
  const HttpResponse placed = Post("/api/v1/placement", R"({"x": 1.5, "y": 2, "theta": null})");
  ASSERT_EQ(placed.result(), http::status::accepted);
  const json p = Body(placed);
  EXPECT_EQ(p["id"], 1);
  EXPECT_EQ(p["state"], "placing");
  EXPECT_TRUE(p["theta"].is_null());
  // One at a time (the backend's 409).
  EXPECT_EQ(Post("/api/v1/placement", R"({"x": 1, "y": 2})").result(), http::status::conflict);

  EXPECT_THAT(Message(Post("/api/v1/placement/1/outcome", R"({"message": "x"})")),
              HasSubstr("field 'placed': missing"));
  EXPECT_THAT(
      Message(Post("/api/v1/placement/1/outcome", R"({"placed": true, "starts": [[1, 2]]})")),
      HasSubstr("each start must be [x, y, theta]"));
  EXPECT_EQ(Post("/api/v1/placement/0/outcome", R"({"placed": true})").result(),
            http::status::bad_request);
  EXPECT_EQ(Post("/api/v1/placement/9/outcome", R"({"placed": true})").result(),
            http::status::not_found);
  const HttpResponse answer = Post("/api/v1/placement/1/outcome",
                                   R"({"placed": true, "message": "ready",
                                       "starts": [[1.5, 1.7, 0], [1.5, 2.3, 0]]})");
  ASSERT_EQ(answer.result(), http::status::ok);
  EXPECT_EQ(Body(answer)["state"], "placed");
  const json starts = Body(answer)["starts"];
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_NEAR(starts[1][1].get<double>(), 2.3, 1e-9);
  EXPECT_NEAR(starts[0][1].get<double>(), 1.7, 1e-9);

  const json state = Body(Get("/api/v1/placement"));
  EXPECT_EQ(state["placement"]["state"], "placed");
  EXPECT_TRUE(state["floor_plan"].is_null());  // The fake has none...
  EXPECT_EQ(Get("/api/v1/floor_plan.png").result(), http::status::not_found);  // ...nor its PNG.
  EXPECT_THAT(backend_.calls(), ElementsAre("PlaceStart x=1.5 y=2 theta=none who=bearer",
                                            "PlaceStart x=1 y=2 theta=none who=bearer",
                                            "AnswerPlacement 9 placed=1 starts=0 who=bearer",
                                            "AnswerPlacement 1 placed=1 starts=2 who=bearer"));
}

TEST_F(PlacementRoutesTest, RefusedWhileAMissionRuns) {
  backend_.AddMission("running");
  const HttpResponse r = Post("/api/v1/placement", R"({"x": 1, "y": 2, "theta": 0.5})");
  EXPECT_EQ(r.result(), http::status::conflict);
  EXPECT_EQ(Body(r)["error"]["code"], "FAILED_PRECONDITION");
}

}  // namespace
}  // namespace cartomatic::gcs
