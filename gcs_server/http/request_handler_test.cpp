#include "gcs_server/http/request_handler.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>

#include "gcs_server/http/json_views.h"
#include "gcs_server/http/testing/fake_backend.h"
#include "shared/testing/test_data.h"

namespace cartomatic::gcs {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

class HandlerTest : public ::testing::Test {
 protected:
  // The throttle has its own tests (hardening_test.cpp): here wrong tokens
  // must keep answering 401.
  static AuthOptions Unthrottled() {
    AuthOptions options;
    options.throttle.free_failures = 1 << 20;
    return options;
  }
  HandlerTest() : auth_(kToken, Unthrottled()) {
    const fs::path temp = cartomatic::testing::TempDir();
    root_ = temp / "web";
    WriteFile(root_ / "index.html", "<html>index</html>");
    WriteFile(root_ / "app.js", "console.log('app')");
    WriteFile(root_ / "assets" / "style.css", "body{}");
    WriteFile(root_ / "assets" / "logo.svg", "<svg/>");
    WriteFile(temp / "secret.txt", "SECRET");
    WriteFile(temp / "web-other" / "x.txt", "SECRET");  // Shares the root's name prefix.
    fs::create_symlink(temp / "secret.txt", root_ / "link.txt");
    options_.web_root = root_;
  }

  HttpResponse Call(http::verb method, const std::string& target, const std::string& body = "",
                    const std::vector<std::pair<std::string, std::string>>& headers = {}) {
    return testing::CallHandler({backend_, auth_, options_, "test-peer"}, method, target, body,
                                headers);
  }
  HttpResponse Get(const std::string& target, bool authed = false) {
    return Call(http::verb::get, target, "", authed ? Bearer() : Headers{});
  }
  HttpResponse Post(const std::string& target, const std::string& body = "", bool authed = true) {
    Headers headers = authed ? Bearer() : Headers{};
    headers.emplace_back("Content-Type", "application/json");
    return Call(http::verb::post, target, body, headers);
  }

  using Headers = std::vector<std::pair<std::string, std::string>>;
  static Headers Bearer() { return {{"Authorization", std::string("Bearer ") + kToken}}; }

  static json Body(const HttpResponse& response) { return json::parse(response.body()); }
  static std::string Code(const HttpResponse& response) {
    return Body(response)["error"]["code"].get<std::string>();
  }
  static std::string Message(const HttpResponse& response) {
    return Body(response)["error"]["message"].get<std::string>();
  }

  testing::FakeBackend backend_;
  Authenticator auth_;
  HandlerOptions options_;
  fs::path root_;
};

TEST_F(HandlerTest, HealthAndSessionAreOpen) {
  HttpResponse health = Get("/api/v1/health");
  EXPECT_EQ(health.result(), http::status::ok);
  EXPECT_EQ(Body(health), json({{"ok", true}, {"version", "0.1.0"}}));
  EXPECT_EQ(health[http::field::cache_control], "no-store");
  EXPECT_EQ(health[http::field::content_type], "application/json");

  EXPECT_EQ(Body(Get("/api/v1/session")), json({{"authenticated", false}}));
  EXPECT_EQ(Body(Get("/api/v1/session", /*authed=*/true)), json({{"authenticated", true}}));
}

TEST_F(HandlerTest, ProtectedRoutesNeedCredentials) {
  backend_.AddMission("running");
  const std::vector<std::pair<http::verb, std::string>> protected_routes = {
      {http::verb::get, "/api/v1/fleet"},
      {http::verb::get, "/api/v1/missions"},
      {http::verb::get, "/api/v1/missions/1"},
      {http::verb::post, "/api/v1/missions"},
      {http::verb::post, "/api/v1/missions/1/abort"},
      {http::verb::post, "/api/v1/robots/0/stop"},
      {http::verb::get, "/api/v1/missions/1/map.pgm"},
      {http::verb::get, "/api/v1/missions/1/map.yaml"},
      {http::verb::get, "/api/v1/missions/1/map.png"},
      {http::verb::get, "/api/v1/missions/1/trajectories.json"},
      {http::verb::get, "/api/v1/missions/1/coverage.json"},
      {http::verb::get, "/api/v1/missions/1/events.json"},
      {http::verb::get, "/api/v1/missions/1/bundle.zip"},
      {http::verb::get, "/api/v1/missions/1/tiles?until=3"},
      {http::verb::get, "/api/v1/live"},
  };
  for (const auto& [method, target] : protected_routes) {
    SCOPED_TRACE(target);
    HttpResponse none = Call(method, target);
    EXPECT_EQ(none.result(), http::status::unauthorized);
    EXPECT_EQ(Code(none), "UNAUTHENTICATED");
    HttpResponse wrong = Call(method, target, "", {{"Authorization", "Bearer nope"}});
    EXPECT_EQ(wrong.result(), http::status::unauthorized);
    HttpResponse bad_cookie = Call(method, target, "", {{"Cookie", "cartomatic_session=forged"}});
    EXPECT_EQ(bad_cookie.result(), http::status::unauthorized);
  }
  for (const std::string& call : backend_.calls()) {
    EXPECT_EQ(call.rfind("SecurityEvent wrong token", 0), 0u)
        << "no backend command ran unauthenticated: " << call;
  }
}

TEST_F(HandlerTest, LoginCookieFlow) {
  HttpResponse wrong = Post("/api/v1/login", R"({"token": "deadbeef"})", false);
  EXPECT_EQ(wrong.result(), http::status::unauthorized);
  EXPECT_EQ(Message(wrong), "wrong token");

  HttpResponse login = Post("/api/v1/login", json({{"token", kToken}}).dump(), false);
  ASSERT_EQ(login.result(), http::status::ok);
  EXPECT_EQ(Body(login), json({{"ok", true}}));
  const std::string set_cookie(login[http::field::set_cookie]);
  EXPECT_THAT(set_cookie, HasSubstr("cartomatic_session="));
  EXPECT_THAT(set_cookie, HasSubstr("; HttpOnly; SameSite=Strict; Path=/"));
  const std::string cookie = set_cookie.substr(0, set_cookie.find(';'));

  const Headers with_cookie = {{"Cookie", "theme=dark; " + cookie},
                               {"Content-Type", "application/json"}};
  EXPECT_EQ(Body(Call(http::verb::get, "/api/v1/session", "", with_cookie)),
            json({{"authenticated", true}}));
  EXPECT_EQ(Call(http::verb::get, "/api/v1/fleet", "", with_cookie).result(), http::status::ok);
  HttpResponse started = Call(http::verb::post, "/api/v1/missions", "", with_cookie);
  EXPECT_EQ(started.result(), http::status::created);
  ASSERT_FALSE(backend_.calls().empty());
  EXPECT_THAT(backend_.calls().back(), HasSubstr("who=session 1"));

  HttpResponse logout = Call(http::verb::post, "/api/v1/logout", "", with_cookie);
  EXPECT_EQ(logout.result(), http::status::ok);
  EXPECT_THAT(std::string(logout[http::field::set_cookie]), HasSubstr("Max-Age=0"));
  EXPECT_EQ(Body(Call(http::verb::get, "/api/v1/session", "", with_cookie)),
            json({{"authenticated", false}}));
  EXPECT_EQ(Call(http::verb::get, "/api/v1/fleet", "", with_cookie).result(),
            http::status::unauthorized);
}

TEST_F(HandlerTest, LoginValidatesItsBody) {
  EXPECT_THAT(Message(Post("/api/v1/login", "{}", false)), HasSubstr("field 'token': required"));
  EXPECT_THAT(Message(Post("/api/v1/login", R"({"token": 5})", false)),
              HasSubstr("field 'token': must be a string"));
  EXPECT_THAT(Message(Post("/api/v1/login", R"({"token": "x", "extra": 1})", false)),
              HasSubstr("field 'extra'"));
  HttpResponse text = Call(http::verb::post, "/api/v1/login", json({{"token", kToken}}).dump(),
                           {{"Content-Type", "text/plain"}});
  EXPECT_EQ(text.result(), http::status::bad_request);
  EXPECT_THAT(Message(text), HasSubstr("Content-Type"));
  // Parameters of the media type are fine.
  HttpResponse charset = Call(http::verb::post, "/api/v1/login", json({{"token", kToken}}).dump(),
                              {{"Content-Type", "Application/JSON; charset=utf-8"}});
  EXPECT_EQ(charset.result(), http::status::ok);
}

// Issue 18 "HTTP edges": each case was accepted (or a 500) on main.
TEST_F(HandlerTest, NumbersOutOfRangeAre400OnEveryPost) {
  backend_.AddMission("running");
  for (const std::string target : {"/api/v1/login", "/api/v1/logout", "/api/v1/missions",
                                   "/api/v1/missions/1/abort", "/api/v1/robots/0/stop"}) {
    SCOPED_TRACE(target);
    HttpResponse r = Post(target, R"({"robots":1e999})", target != "/api/v1/login");
    EXPECT_EQ(r.result(), http::status::bad_request);
    EXPECT_EQ(Code(r), "INVALID_ARGUMENT");
    EXPECT_THAT(Message(r), HasSubstr("malformed JSON"));
    EXPECT_THAT(Message(r), Not(HasSubstr("json.exception")));
  }
}

TEST_F(HandlerTest, UnknownFieldsAreRefusedOnEveryPost) {
  backend_.AddMission("running");
  for (const std::string target : {"/api/v1/logout", "/api/v1/missions", "/api/v1/missions/1/abort",
                                   "/api/v1/robots/0/stop"}) {
    SCOPED_TRACE(target);
    HttpResponse r = Post(target, R"({"force": true})");
    EXPECT_EQ(r.result(), http::status::bad_request);
    EXPECT_THAT(Message(r), HasSubstr("field 'force': unknown"));
  }
  EXPECT_TRUE(backend_.calls().empty());
}

TEST_F(HandlerTest, EmptyPostStillNeedsJsonContentType) {
  backend_.AddMission("running");
  for (const std::string target : {"/api/v1/login", "/api/v1/logout", "/api/v1/missions",
                                   "/api/v1/missions/1/abort", "/api/v1/robots/0/stop"}) {
    SCOPED_TRACE(target);
    Headers headers = Bearer();
    headers.emplace_back("Content-Type", "text/plain");
    for (const Headers& h : {Bearer(), headers}) {
      HttpResponse r = Call(http::verb::post, target, "", h);
      EXPECT_EQ(r.result(), http::status::bad_request);
      EXPECT_THAT(Message(r), HasSubstr("Content-Type"));
    }
  }
  EXPECT_TRUE(backend_.calls().empty());
}

TEST_F(HandlerTest, MutatingRequestsFromAnotherOriginAreRefused) {
  backend_.AddMission("running");
  for (const std::string target : {"/api/v1/login", "/api/v1/logout", "/api/v1/missions",
                                   "/api/v1/missions/1/abort", "/api/v1/robots/0/stop"}) {
    SCOPED_TRACE(target);
    Headers headers = Bearer();
    headers.emplace_back("Content-Type", "application/json");
    headers.emplace_back("Origin", "http://evil.example");
    HttpResponse r = Call(http::verb::post, target, "{}", headers);
    EXPECT_EQ(r.result(), http::status::forbidden);
    EXPECT_EQ(Code(r), "PERMISSION_DENIED");
  }
  EXPECT_TRUE(backend_.calls().empty());
  // The server's own origin (the Host header) and loopback pass.
  Headers own = Bearer();
  own.emplace_back("Content-Type", "application/json");
  own.emplace_back("Origin", "http://127.0.0.1:8080");
  EXPECT_EQ(Call(http::verb::post, "/api/v1/robots/0/stop", "{}", own).result(), http::status::ok);
}

TEST_F(HandlerTest, BearerCommandsReachTheBackendAsBearer) {
  const int64_t id = backend_.AddMission("running");
  HttpResponse stop = Post("/api/v1/robots/2/stop");
  EXPECT_EQ(stop.result(), http::status::ok);
  EXPECT_EQ(Body(stop), json({{"ok", true}}));
  HttpResponse abort = Post("/api/v1/missions/" + std::to_string(id) + "/abort");
  EXPECT_EQ(abort.result(), http::status::ok);
  EXPECT_EQ(Body(abort)["state"], "aborted");
  EXPECT_THAT(backend_.calls(),
              ::testing::ElementsAre("StopRobot 2 who=bearer", "AbortMission 1 who=bearer"));
  // Scheme name is case-insensitive.
  EXPECT_EQ(Call(http::verb::get, "/api/v1/fleet", "",
                 {{"Authorization", std::string("bearer ") + kToken}})
                .result(),
            http::status::ok);
}

TEST_F(HandlerTest, FleetAndMissions) {
  FleetState fleet;
  fleet.t = TimeFromSeconds(1.5);
  fleet.robots.resize(1);
  fleet.robots[0].status.robot = 4;
  backend_.SetFleet(fleet);
  const json body = Body(Get("/api/v1/fleet", true));
  EXPECT_EQ(body, FleetJson(fleet)) << "the fleet through its view";
  EXPECT_EQ(body["t"], 1.5);
  EXPECT_EQ(body["robots"][0]["id"], 4);
  backend_.AddMission("finished");
  backend_.AddMission("finished");
  json missions = Body(Get("/api/v1/missions", true));
  ASSERT_EQ(missions["missions"].size(), 2u);
  EXPECT_EQ(missions["missions"][0]["id"], 2) << "newest first";
  EXPECT_EQ(Body(Get("/api/v1/missions/1", true))["id"], 1);
  HttpResponse missing = Get("/api/v1/missions/9", true);
  EXPECT_EQ(missing.result(), http::status::not_found);
  EXPECT_EQ(Code(missing), "NOT_FOUND");
}

TEST_F(HandlerTest, StartMissionValidatesFieldsByName) {
  struct Case {
    std::string body;
    std::string message;
  };
  const std::vector<Case> cases = {
      {R"({"robots": 0})", "field 'robots': must be an integer 1..64"},
      {R"({"robots": 65})", "field 'robots'"},
      {R"({"robots": 2.5})", "field 'robots'"},
      {R"({"robots": "2"})", "field 'robots'"},
      {R"({"robots": true})", "field 'robots'"},
      {R"({"time_limit_s": -1})", "field 'time_limit_s'"},
      {R"({"time_limit_s": "soon"})", "field 'time_limit_s'"},
      {R"({"strategy": 3})", "field 'strategy': must be a string"},
      {R"({"strategy": "min pos; rm -rf"})", "field 'strategy'"},
      {R"({"robot": 3})", "field 'robot': unknown"},
      {R"([1, 2])", "body: must be a JSON object"},
      {R"({"robots": )", "body: malformed JSON"},
      {"\xff\xfe", "body: malformed JSON"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.body);
    HttpResponse response = Post("/api/v1/missions", c.body);
    EXPECT_EQ(response.result(), http::status::bad_request);
    EXPECT_EQ(Code(response), "INVALID_ARGUMENT");
    EXPECT_THAT(Message(response), HasSubstr(c.message));
  }
  EXPECT_TRUE(backend_.calls().empty());
}

TEST_F(HandlerTest, StartMissionPassesOptionsAndMapsBackendErrors) {
  HttpResponse too_many = Post("/api/v1/missions", R"({"robots": 5})");
  EXPECT_EQ(too_many.result(), http::status::service_unavailable);
  EXPECT_EQ(Code(too_many), "UNAVAILABLE");

  HttpResponse started =
      Post("/api/v1/missions", R"({"robots": 2, "time_limit_s": 60, "strategy": "greedy"})");
  ASSERT_EQ(started.result(), http::status::created);
  EXPECT_EQ(Body(started)["state"], "running");
  EXPECT_EQ(backend_.calls().back(),
            "StartMission robots=2 time_limit_s=60 strategy=greedy who=bearer");

  HttpResponse again = Post("/api/v1/missions", "");
  EXPECT_EQ(again.result(), http::status::conflict);
  EXPECT_EQ(Code(again), "FAILED_PRECONDITION");
  EXPECT_EQ(backend_.calls().back(),
            "StartMission robots=all time_limit_s=1800 strategy= who=bearer");
}

TEST_F(HandlerTest, AbortAndStopErrors) {
  backend_.AddMission("finished");
  EXPECT_EQ(Post("/api/v1/missions/1/abort").result(), http::status::conflict);
  EXPECT_EQ(Post("/api/v1/missions/7/abort").result(), http::status::not_found);
  EXPECT_EQ(Post("/api/v1/robots/1/stop").result(), http::status::conflict);
  EXPECT_EQ(Post("/api/v1/robots/99/stop").result(), http::status::not_found);
}

TEST_F(HandlerTest, BadPathParametersAre400) {
  for (const std::string target :
       {"/api/v1/missions/0", "/api/v1/missions/-1", "/api/v1/missions/abc", "/api/v1/missions/1e3",
        "/api/v1/missions/99999999999999999999"}) {
    SCOPED_TRACE(target);
    HttpResponse response = Get(target, true);
    EXPECT_EQ(response.result(), http::status::bad_request);
    EXPECT_THAT(Message(response), HasSubstr("path parameter 'id'"));
  }
  EXPECT_EQ(Post("/api/v1/robots/x/stop").result(), http::status::bad_request);
  EXPECT_EQ(Post("/api/v1/robots/0/stop").result(), http::status::conflict) << "robot 0 is valid";
}

TEST_F(HandlerTest, DownloadsCarryAttachmentNames) {
  backend_.AddMission("finished");
  for (const std::string name : {"map.pgm", "map.yaml", "map.png", "trajectories.json",
                                 "coverage.json", "events.json", "bundle.zip"}) {
    SCOPED_TRACE(name);
    HttpResponse response = Get("/api/v1/missions/1/" + name, true);
    ASSERT_EQ(response.result(), http::status::ok);
    EXPECT_EQ(response[http::field::content_disposition],
              "attachment; filename=\"mission-1-" + name + "\"");
    EXPECT_EQ(response.body(), "fake " + name + " of mission 1");
    EXPECT_EQ(response[http::field::cache_control], "no-cache");
    EXPECT_FALSE(response[http::field::etag].empty());
  }
  EXPECT_EQ(Get("/api/v1/missions/1/map.exe", true).result(), http::status::not_found);
  EXPECT_EQ(Get("/api/v1/missions/2/map.pgm", true).result(), http::status::not_found);
}

// Downloads carry a strong ETag of their bytes; If-None-Match with it (or
// "*", or in a list, or weak) is 304 without a body, another tag the body.
TEST_F(HandlerTest, DownloadsAnswerIfNoneMatchWithNotModified) {
  backend_.AddMission("finished");
  // The fake backend's downloads (map3d.ply is one of them at the real station).
  const std::string target = "/api/v1/missions/1/map.pgm";
  HttpResponse first = Get(target, true);
  ASSERT_EQ(first.result(), http::status::ok);
  const std::string tag(first[http::field::etag]);
  ASSERT_GE(tag.size(), 3u);
  EXPECT_EQ(tag.front(), '"');
  EXPECT_NE(std::string(Get("/api/v1/missions/1/map.yaml", true)[http::field::etag]), tag);
  for (const std::string& header :
       std::vector<std::string>{tag, "W/" + tag, "\"x\", " + tag, std::string("*")}) {
    SCOPED_TRACE(header);
    Headers headers = Bearer();
    headers.emplace_back("If-None-Match", header);
    HttpResponse again = Call(http::verb::get, target, "", headers);
    EXPECT_EQ(again.result(), http::status::not_modified);
    EXPECT_TRUE(again.body().empty());
    EXPECT_EQ(again[http::field::etag], tag);
  }
  Headers other = Bearer();
  other.emplace_back("If-None-Match", "\"0000000000000000-0\"");
  HttpResponse changed = Call(http::verb::get, target, "", other);
  EXPECT_EQ(changed.result(), http::status::ok);
  EXPECT_EQ(changed.body(), first.body());
}

TEST_F(HandlerTest, TilesHonourUntil) {
  backend_.AddMission("running");
  backend_.AddTile(1, {0, 0, 1, 0.05f, 1.0f, 10});
  backend_.AddTile(1, {1, 0, 2, 0.05f, 5.0f, 20});
  auto all = testing::ParseTileFrame(Get("/api/v1/missions/1/tiles", true).body());
  ASSERT_TRUE(all);
  EXPECT_EQ(all->tiles.size(), 2u);
  auto early = testing::ParseTileFrame(Get("/api/v1/missions/1/tiles?until=2.5", true).body());
  ASSERT_TRUE(early);
  ASSERT_EQ(early->tiles.size(), 1u);
  EXPECT_EQ(early->tiles[0].version, 1u);
  EXPECT_EQ(Get("/api/v1/missions/1/tiles?until=%35", true).result(), http::status::ok);
  for (const std::string bad :
       {"?until=soon", "?until=", "?until=1x", "?until=nan", "?until=%zz"}) {
    SCOPED_TRACE(bad);
    HttpResponse response = Get("/api/v1/missions/1/tiles" + bad, true);
    EXPECT_EQ(response.result(), http::status::bad_request);
  }
  EXPECT_THAT(Message(Get("/api/v1/missions/1/tiles?until=soon", true)),
              HasSubstr("query parameter 'until'"));
}

// Issue 16 §4: the objects' poll and crop routes.
TEST_F(HandlerTest, ObjectsPollAndCropRoutes) {
  backend_.AddMission("running");
  HttpResponse none = Get("/api/v1/missions/1/objects", true);
  EXPECT_EQ(none.result(), http::status::not_found);
  EXPECT_THAT(Message(none), HasSubstr("has no objects"));
  EXPECT_EQ(Get("/api/v1/missions/1/objects?since=4", true).result(), http::status::not_found);
  for (const std::string bad : {"?since=soon", "?since=-1", "?since=", "?since=%zz"}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(Get("/api/v1/missions/1/objects" + bad, true).result(), http::status::bad_request);
  }
  EXPECT_THAT(Message(Get("/api/v1/missions/1/objects?since=soon", true)),
              HasSubstr("query parameter 'since'"));
  EXPECT_EQ(Get("/api/v1/missions/1/objects", false).result(), http::status::unauthorized);
  // A crop is a download (the fake has none: 404 from the backend, not the router).
  EXPECT_THAT(Message(Get("/api/v1/missions/1/objects/3.png", true)),
              ::testing::Not(HasSubstr("no such route")));
  for (const std::string bad : {"objects/x.png", "objects/3.jpg", "objects/.png"}) {
    SCOPED_TRACE(bad);
    EXPECT_THAT(Message(Get("/api/v1/missions/1/" + bad, true)), HasSubstr("no such route"));
  }
}

TEST_F(HandlerTest, UnknownRoutesAndMethods) {
  for (const std::string target : {"/api/v1/nope", "/api/v1/missions/1/abort/x", "/api/v2/health",
                                   "/api", "/api/v1/", "/api/v1/missions/", "/api/x.js"}) {
    SCOPED_TRACE(target);
    HttpResponse response = Get(target, true);
    EXPECT_EQ(response.result(), http::status::not_found);
    EXPECT_EQ(Code(response), "NOT_FOUND");
    EXPECT_EQ(response[http::field::cache_control], "no-store");
  }
  struct Case {
    http::verb method;
    std::string target;
    std::string allow;
  };
  for (const Case& c : std::vector<Case>{{http::verb::get, "/api/v1/login", "POST"},
                                         {http::verb::delete_, "/api/v1/missions", "GET, POST"},
                                         {http::verb::post, "/api/v1/health", "GET"},
                                         {http::verb::put, "/api/v1/missions/1", "GET"},
                                         {http::verb::get, "/api/v1/robots/1/stop", "POST"},
                                         {http::verb::post, "/index.html", "GET"}}) {
    SCOPED_TRACE(c.target);
    HttpResponse response = Call(c.method, c.target, "", Bearer());
    EXPECT_EQ(response.result(), http::status::method_not_allowed);
    EXPECT_EQ(response[http::field::allow], c.allow);
    EXPECT_EQ(Code(response), "METHOD_NOT_ALLOWED");
  }
}

TEST_F(HandlerTest, BodyOverTheLimitIs413) {
  HttpResponse response = Post("/api/v1/missions", std::string(64 * 1024 + 1, ' '));
  EXPECT_EQ(response.result(), http::status::payload_too_large);
  EXPECT_EQ(Code(response), "PAYLOAD_TOO_LARGE");
}

TEST_F(HandlerTest, ServesStaticFilesWithTypes) {
  HttpResponse index = Get("/");
  ASSERT_EQ(index.result(), http::status::ok);
  EXPECT_EQ(index.body(), "<html>index</html>");
  EXPECT_EQ(index[http::field::content_type], "text/html; charset=utf-8");
  HttpResponse js = Get("/app.js?v=3");
  EXPECT_EQ(js.body(), "console.log('app')");
  EXPECT_EQ(js[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(Get("/assets/style.css")[http::field::content_type], "text/css; charset=utf-8");
  EXPECT_EQ(Get("/assets/logo.svg")[http::field::content_type], "image/svg+xml");
  EXPECT_EQ(Get("/assets/%6Cogo.svg").body(), "<svg/>") << "percent-decoded";
}

TEST_F(HandlerTest, SinglePageAppFallback) {
  EXPECT_EQ(Get("/missions/3").body(), "<html>index</html>");
  EXPECT_EQ(Get("/replay").body(), "<html>index</html>");
  EXPECT_EQ(Get("/assets").body(), "<html>index</html>") << "a directory is not served";
  EXPECT_EQ(Get("/missing.js").result(), http::status::not_found);
  EXPECT_EQ(Get("/assets/missing.png").result(), http::status::not_found);
}

TEST_F(HandlerTest, NoWebRootMeans404) {
  options_.web_root.clear();
  EXPECT_EQ(Get("/").result(), http::status::not_found);
  EXPECT_EQ(Get("/api/v1/health").result(), http::status::ok);
}

TEST_F(HandlerTest, TraversalNeverLeavesTheRoot) {
  const std::vector<std::string> attacks = {
      "/../secret.txt",
      "/assets/../../secret.txt",
      "/%2e%2e/secret.txt",
      "/%2E%2E/secret.txt",
      "/.%2e/secret.txt",
      "/%2e%2e%2fsecret.txt",
      "/assets/%2e%2e/%2e%2e/secret.txt",
      "/..%5csecret.txt",
      "/..\\secret.txt",
      "/%00/../secret.txt",
      "/index.html%00.js",
      "/link.txt",  // A symbolic link leading out of the root.
      "/../web-other/x.txt",
      "/%252e%252e/secret.txt",  // Double encoding stays a (missing) literal name.
      "//etc/passwd",
      "/%2fetc%2fpasswd",
      "/etc/passwd",
      "http://127.0.0.1/../secret.txt",
      "*",
      "secret.txt",
      "/%",
      "/%g1",
  };
  for (const std::string& target : attacks) {
    SCOPED_TRACE(target);
    HttpResponse response = Get(target);
    const unsigned code = response.result_int();
    if (code == 200) {
      // Only the SPA page may come back (for paths without a dot), never a file outside.
      EXPECT_EQ(response.body(), "<html>index</html>");
    } else {
      EXPECT_GE(code, 400u);
      EXPECT_LT(code, 500u);
    }
    EXPECT_THAT(response.body(), Not(HasSubstr("SECRET")));
    EXPECT_THAT(response.body(), Not(HasSubstr("root:")));
  }
}

TEST_F(HandlerTest, HelpersParseQueriesAndMapCodes) {
  auto query = ParseQuery("until=1.5&x=a%20b+c&&flag");
  ASSERT_TRUE(query);
  EXPECT_EQ(query->at("until"), "1.5");
  EXPECT_EQ(query->at("x"), "a b c");
  EXPECT_EQ(query->at("flag"), "");
  EXPECT_FALSE(ParseQuery("a=%4"));
  EXPECT_EQ(HttpErrorFor(StatusCode::kFailedPrecondition).status, http::status::conflict);
  EXPECT_EQ(HttpErrorFor(StatusCode::kUnavailable).status, http::status::service_unavailable);
  EXPECT_EQ(HttpErrorFor(StatusCode::kInternal).code, "INTERNAL");
  EXPECT_EQ(HttpErrorFor(StatusCode::kDataLoss).status, http::status::internal_server_error);
}

// Random methods, targets, headers and bodies: every answer is a well-formed
// response (JSON error bodies for errors), never a crash or a 5xx.
TEST_F(HandlerTest, FuzzRandomRequests) {
  backend_.AddMission("running");
  std::mt19937 rng(20240611);
  const std::vector<http::verb> methods = {
      http::verb::get,  http::verb::post,    http::verb::put,   http::verb::delete_,
      http::verb::head, http::verb::options, http::verb::patch, http::verb::unknown};
  const std::vector<std::string> pieces = {
      "/",       "api",        "v1",  "missions", "1", "abort", "robots",     "stop", "tiles",
      "?until=", "map.pgm",    "..",  "%2e",      "%", "\\",    "login",      "live", "0",
      "-1",      "index.html", "%00", "fleet",    "&", "=",     "bundle.zip", "\xff", " "};
  const std::vector<std::string> bodies = {"",
                                           "{}",
                                           "{\"robots\":3}",
                                           "{\"token\":\"x\"}",
                                           "[",
                                           "null",
                                           "{\"robots\":1e400}",
                                           "\"str\"",
                                           "{\"a\":{\"b\":[1,2,{\"c\":null}]}}",
                                           std::string(1000, '['),
                                           "\xc3\x28"};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  for (int i = 0; i < 4000 && std::chrono::steady_clock::now() < deadline; ++i) {
    std::string target;
    const int n = std::uniform_int_distribution<int>(0, 8)(rng);
    for (int k = 0; k < n; ++k) {
      target += pieces[std::uniform_int_distribution<size_t>(0, pieces.size() - 1)(rng)];
      if (rng() % 2) target += "/";
    }
    if (rng() % 4 != 0) target = "/" + target;
    std::string body = bodies[std::uniform_int_distribution<size_t>(0, bodies.size() - 1)(rng)];
    if (!body.empty() && rng() % 3 == 0) body.resize(rng() % body.size());  // Truncated.
    Headers headers;
    if (rng() % 2) headers.emplace_back("Content-Type", rng() % 2 ? "application/json" : "x/y");
    if (rng() % 2) headers = Bearer();
    const http::verb method = methods[rng() % methods.size()];
    HttpRequest request{method, target, 11};
    if (method == http::verb::unknown) request.method_string("BREW");
    for (const auto& [name, value] : headers) request.set(name, value);
    request.body() = body;
    request.prepare_payload();
    RequestContext context{backend_, auth_, options_, "fuzz"};
    HttpResponse response = HandleRequest(request, context);
    SCOPED_TRACE(target);
    ASSERT_GE(response.result_int(), 200u);
    ASSERT_LT(response.result_int(), 500u) << response.body();
    if (response.result_int() >= 400) {
      ASSERT_NO_THROW(json::parse(response.body()));
    }
    ASSERT_THAT(response.body(), Not(HasSubstr("SECRET")));
  }
}

}  // namespace
}  // namespace cartomatic::gcs
