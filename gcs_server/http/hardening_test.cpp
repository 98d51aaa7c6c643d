// Issue 18 §4, the rest of the HTTP hardening: login throttling with
// backoff, failed attempts as events without the secret, and an audit of
// every error path for server files, SQL and system error texts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcs_server/http/foxglove_protocol.h"
#include "gcs_server/http/foxglove_session.h"
#include "gcs_server/http/login_throttle.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/shared_state.h"
#include "gcs_server/http/testing/fake_backend.h"
#include "gcs_server/http/websocket_session.h"

namespace cartomatic::gcs {
namespace {

using json = nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";
constexpr char kWrong[] = "ffffffffffffffffffffffffffffffff";
using Headers = std::vector<std::pair<std::string, std::string>>;

class HardeningTest : public ::testing::Test {
 protected:
  HardeningTest() : auth_(kToken) {}

  HttpResponse Call(http::verb method, const std::string& target, const std::string& body,
                    const Headers& headers, const std::string& peer = "10.0.0.7:40001") {
    return testing::CallHandler({backend_, auth_, options_, peer}, method, target, body, headers);
  }
  HttpResponse Login(const std::string& token, const std::string& peer = "10.0.0.7:40001") {
    return Call(http::verb::post, "/api/v1/login", json{{"token", token}}.dump(),
                {{"Content-Type", "application/json"}}, peer);
  }
  std::vector<std::string> SecurityEvents() const {
    std::vector<std::string> events;
    for (const std::string& call : backend_.calls()) {
      if (call.rfind("SecurityEvent ", 0) == 0) events.push_back(call);
    }
    return events;
  }

  testing::FakeBackend backend_;
  Authenticator auth_;
  HandlerOptions options_;
};

TEST_F(HardeningTest, WrongLoginsBackOffPerAddressAndAreLoggedWithoutTheToken) {
  for (int i = 0; i < 5; ++i) EXPECT_EQ(Login(kWrong).result_int(), 401u) << i;
  // The sixth attempt waits, whatever its token: a guesser learns nothing.
  const HttpResponse refused = Login(kToken);
  EXPECT_EQ(refused.result_int(), 429u);
  EXPECT_THAT(refused.body(), HasSubstr("RESOURCE_EXHAUSTED"));
  EXPECT_EQ(refused[http::field::retry_after], "1");
  // Another address is not affected, nor the same address on another port.
  EXPECT_EQ(Login(kToken, "10.0.0.8:5000").result_int(), 200u);
  EXPECT_EQ(Login(kToken, "10.0.0.7:40002").result_int(), 429u);

  const std::vector<std::string> events = SecurityEvents();
  ASSERT_EQ(events.size(), 5u);
  EXPECT_THAT(events[0], HasSubstr("wrong token (login) from 10.0.0.7, 1 in a row"));
  EXPECT_THAT(events[4], HasSubstr("5 in a row; next attempt in 1 s"));
  for (const std::string& e : events) {
    EXPECT_THAT(e, Not(HasSubstr(kWrong)));
    EXPECT_THAT(e, Not(HasSubstr(kToken)));
    EXPECT_THAT(e, Not(HasSubstr("40001"))) << "the address, not the port";
  }
}

TEST_F(HardeningTest, WrongBearerTokensCountLikeLogins) {
  const Headers wrong = {{"Authorization", std::string("Bearer ") + kWrong}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(Call(http::verb::get, "/api/v1/fleet", "", wrong).result_int(), 401u) << i;
  }
  EXPECT_EQ(Call(http::verb::get, "/api/v1/fleet", "", wrong).result_int(), 429u);
  EXPECT_EQ(Login(kToken).result_int(), 429u) << "one budget per address";
  ASSERT_EQ(SecurityEvents().size(), 5u);
  EXPECT_THAT(SecurityEvents()[0], HasSubstr("wrong token (bearer)"));
  // No credentials at all is not a guess.
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(Call(http::verb::get, "/api/v1/fleet", "", {}, "10.0.0.9:1").result_int(), 401u);
  }
  EXPECT_EQ(SecurityEvents().size(), 5u);
}

// Issue 18 leftovers (harden3): a wrong token on the WebSocket upgrade (the
// live socket's bearer header, /foxglove's ?token=) was not throttled.
TEST_F(HardeningTest, WrongTokensOnTheWebSocketUpgradesAreThrottledLikeLogins) {
  SharedState state(ServerOptions{}, backend_, auth_);
  const std::string peer = "10.0.0.7:40001";
  auto live = [&](const std::string& token) {
    HttpRequest request{http::verb::get, "/api/v1/live", 11};
    request.set(http::field::host, "127.0.0.1:8080");
    request.set(http::field::authorization, "Bearer " + token);
    return CheckLiveUpgrade(request, state, peer);
  };
  auto foxglove = [&](const std::string& token, const std::string& from) {
    HttpRequest request{http::verb::get, "/foxglove?token=" + token, 11};
    request.set(http::field::host, "127.0.0.1:8080");
    request.set(http::field::sec_websocket_protocol, std::string(kFoxgloveSubprotocol));
    return CheckFoxgloveUpgrade(request, state, from);
  };
  ASSERT_TRUE(live(kToken).who.has_value()) << "the right token still upgrades";
  for (int i = 0; i < 3; ++i) {
    const LiveUpgradeCheck c = live(kWrong);
    EXPECT_FALSE(c.who.has_value());
    EXPECT_EQ(c.refusal.result_int(), 401u) << i;
  }
  for (int i = 0; i < 2; ++i) EXPECT_EQ(foxglove(kWrong, peer).refusal.result_int(), 401u) << i;
  // Five wrong tokens over both sockets: the address waits, whatever it sends.
  const LiveUpgradeCheck refused = live(kToken);
  EXPECT_FALSE(refused.who.has_value());
  EXPECT_EQ(refused.refusal.result_int(), 429u);
  EXPECT_EQ(refused.refusal[http::field::retry_after], "1");
  EXPECT_FALSE(refused.refusal.keep_alive());
  EXPECT_EQ(foxglove(kToken, peer).refusal.result_int(), 429u);
  EXPECT_EQ(Login(kToken).result_int(), 429u) << "one budget per address, REST included";
  EXPECT_TRUE(foxglove(kToken, "10.0.0.8:5000").who.has_value()) << "another address is not";

  const std::vector<std::string> events = SecurityEvents();
  ASSERT_EQ(events.size(), 5u);
  EXPECT_THAT(events[0], HasSubstr("wrong token (websocket bearer) from 10.0.0.7, 1 in a row"));
  EXPECT_THAT(events[3], HasSubstr("wrong token (foxglove token) from 10.0.0.7, 4 in a row"));
  for (const std::string& e : events) {
    EXPECT_THAT(e, Not(HasSubstr(kWrong)));
    EXPECT_THAT(e, Not(HasSubstr(kToken)));
  }
}

TEST(LoginThrottleTest, BackoffDoublesUpToTheCapAndIsForgotten) {
  LoginThrottle throttle({.free_failures = 2,
                          .base_delay = 1000ms,
                          .max_delay = 8000ms,
                          .forget_after = 60000ms,
                          .max_addresses = 100,
                          .global_failures_per_minute = 1000});
  auto t = std::chrono::steady_clock::time_point{} + 10h;
  EXPECT_EQ(throttle.RecordFailure("a", t).next_wait, 0ms);
  EXPECT_EQ(throttle.RecordFailure("a", t).next_wait, 1000ms);
  EXPECT_FALSE(throttle.Check("a", t + 999ms).allowed);
  EXPECT_EQ(throttle.Check("a", t + 400ms).retry_after, 600ms);
  EXPECT_TRUE(throttle.Check("a", t + 1000ms).allowed);
  std::vector<std::chrono::milliseconds> waits;
  for (int i = 0; i < 5; ++i) waits.push_back(throttle.RecordFailure("a", t).next_wait);
  EXPECT_THAT(waits, ::testing::ElementsAre(2000ms, 4000ms, 8000ms, 8000ms, 8000ms));
  EXPECT_TRUE(throttle.Check("b", t).allowed);
  // Quiet long enough: starts over.
  EXPECT_TRUE(throttle.Check("a", t + 61s).allowed);
  EXPECT_EQ(throttle.RecordFailure("a", t + 61s).consecutive, 1);
  throttle.RecordSuccess("a");
  EXPECT_EQ(throttle.tracked_addresses(), 0u);
}

TEST(LoginThrottleTest, AllAddressesTogetherAreBoundedAndTheTableIsCapped) {
  LoginThrottle throttle({.free_failures = 5,
                          .base_delay = 1000ms,
                          .max_delay = 8000ms,
                          .forget_after = 60000ms,
                          .max_addresses = 50,
                          .global_failures_per_minute = 100});
  const auto t = std::chrono::steady_clock::time_point{} + 10h;
  int reached = 0;
  for (int i = 0; i < 100; ++i) {
    reached += throttle.RecordFailure("10.1." + std::to_string(i), t).global_bound_reached;
  }
  EXPECT_EQ(reached, 1);
  EXPECT_EQ(throttle.tracked_addresses(), 50u) << "the least recent forgotten";
  const ThrottleVerdict fresh = throttle.Check("192.168.1.1", t + 10s);
  EXPECT_FALSE(fresh.allowed);
  EXPECT_TRUE(fresh.global);
  EXPECT_EQ(fresh.retry_after, 50000ms);
  EXPECT_TRUE(throttle.Check("192.168.1.1", t + 60s).allowed);
}

TEST(LoginThrottleTest, PeerAddressDropsThePort) {
  EXPECT_EQ(PeerAddress("127.0.0.1:53412"), "127.0.0.1");
  EXPECT_EQ(PeerAddress("[::1]:8080"), "::1");
  EXPECT_EQ(PeerAddress("unknown peer"), "unknown peer");
}

// Every route that passes a Status of the station to the client, with the
// errors a store or a filesystem could give: no path, SQL or system text
// reaches the body; the HTTP status still follows the code.
TEST_F(HardeningTest, ErrorPathsRevealNoServerFilesSqlOrSystemTexts) {
  backend_.AddMission("finished");
  const std::vector<Status> failures = {
      UnavailableError("/var/lib/cartomatic/missions.db: cannot open (unable to open database "
                       "file)"),
      DataLossError("/home/op/data/missions.db: file is not a database"),
      InvalidArgumentError("/srv/d/missions.db: INSERT INTO events VALUES (?): constraint failed"),
      InternalError("std::filesystem::filesystem_error: cannot open: No such file or directory "
                    "[/tmp/x/mosaic]"),
      NotFoundError("'/data/tiles/7' : No such file or directory"),
      FailedPreconditionError("cannot lock /run/cartomatic.lock: Permission denied"),
  };
  const Headers bearer = {{"Authorization", std::string("Bearer ") + kToken},
                          {"Content-Type", "application/json"}};
  struct Route {
    http::verb method;
    std::string target;
  };
  const std::vector<Route> routes = {
      {http::verb::get, "/api/v1/missions"},
      {http::verb::get, "/api/v1/missions/1"},
      {http::verb::post, "/api/v1/missions"},
      {http::verb::post, "/api/v1/missions/1/abort"},
      {http::verb::post, "/api/v1/robots/0/stop"},
      {http::verb::get, "/api/v1/missions/1/map.pgm"},
      {http::verb::get, "/api/v1/missions/1/bundle.zip"},
      {http::verb::get, "/api/v1/missions/1/tiles"},
  };
  const std::vector<std::string> secrets = {"/var",  "/home",   "/srv",       "/tmp",
                                            "/data", "/run",    ".db",        "INSERT",
                                            "std::", "No such", "Permission", "filesystem"};
  for (const Status& failure : failures) {
    backend_.FailWith(failure);
    for (const Route& route : routes) {
      const HttpResponse r = Call(route.method, route.target, "", bearer);
      SCOPED_TRACE(route.target + " with " + failure.ToString());
      EXPECT_EQ(r.result(), HttpErrorFor(failure.code()).status);
      const json body = json::parse(r.body(), nullptr, false);
      ASSERT_TRUE(body.is_object()) << r.body();
      const std::string message = body["error"]["message"].get<std::string>();
      EXPECT_FALSE(message.empty());
      for (const std::string& s : secrets) EXPECT_THAT(message, Not(HasSubstr(s)));
    }
  }
  // The station's own messages pass unchanged.
  backend_.FailWith(FailedPreconditionError("mission 3 is running; abort it first"));
  EXPECT_THAT(Call(http::verb::post, "/api/v1/missions", "", bearer).body(),
              HasSubstr("mission 3 is running; abort it first"));
  EXPECT_EQ(PublicMessage(UnavailableError("asked for 3 robots but 2 are alive")),
            "asked for 3 robots but 2 are alive");
}

}  // namespace
}  // namespace cartomatic::gcs
