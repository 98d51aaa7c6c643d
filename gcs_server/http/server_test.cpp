#include "gcs_server/http/server.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>

#include "gcs_server/http/testing/fake_backend.h"
#include "gcs_server/http/testing/test_clients.h"

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
using json = nlohmann::json;
using testing::FakeTile;
using ::testing::HasSubstr;
using testing::Headers;
using testing::WsClient;
using testing::WsMessage;
using namespace std::chrono_literals;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";

Headers Bearer() { return {{"Authorization", std::string("Bearer ") + kToken}}; }

class ServerTest : public ::testing::Test {
 protected:
  ServerTest() : auth_(kToken) {}
  ~ServerTest() override {
    if (server_) server_->Stop();
  }

  void StartServer(ServerOptions options = {}) {
    options.bind_address = "127.0.0.1";
    options.port = 0;
    server_ = std::make_unique<Server>(options, backend_, auth_);
    const Status status = server_->Start();
    ASSERT_TRUE(status.ok()) << status.ToString();
    ASSERT_NE(server_->port(), 0);
  }

  // Connects with the bearer token and subscribes; returns the hello.
  json Subscribe(WsClient& client, const std::string& request = R"({"type":"subscribe"})") {
    EXPECT_FALSE(client.Connect(server_->port(), Bearer()));
    EXPECT_FALSE(client.Send(request));
    WsMessage hello;
    EXPECT_FALSE(client.Read(&hello));
    EXPECT_FALSE(hello.binary);
    return json::parse(hello.data, nullptr, false);
  }

  // Reads until a text message of `type` arrives (skipping others), or fails.
  std::optional<json> ReadUntilType(WsClient& client, const std::string& type) {
    for (int i = 0; i < 10000; ++i) {
      WsMessage message;
      if (client.Read(&message)) return std::nullopt;
      if (message.binary) continue;
      json parsed = json::parse(message.data, nullptr, false);
      if (parsed.is_object() && parsed.value("type", "") == type) return parsed;
    }
    return std::nullopt;
  }

  testing::FakeBackend backend_;
  Authenticator auth_;
  std::unique_ptr<Server> server_;
};

TEST_F(ServerTest, StartNamesTheAddressOnBindErrors) {
  StartServer();
  ServerOptions clash;
  clash.port = server_->port();
  Server second(clash, backend_, auth_);
  const Status status = second.Start();
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  EXPECT_THAT(status.message(), HasSubstr("127.0.0.1:" + std::to_string(server_->port())));

  ServerOptions bad;
  bad.bind_address = "not-an-address";
  Server third(bad, backend_, auth_);
  EXPECT_EQ(third.Start().code(), StatusCode::kInvalidArgument);
  third.Stop();  // Stop without a successful start is harmless.
}

TEST_F(ServerTest, StopIsIdempotent) {
  StartServer();
  server_->Stop();
  server_->Stop();
}

TEST_F(ServerTest, KeepAliveServesSeveralRequestsOnOneConnection) {
  StartServer();
  const std::string two =
      "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n"
      "GET /api/v1/session HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  bool completed = false;
  const std::string reply = testing::RawExchange(server_->port(), two, 10s, false, &completed);
  EXPECT_TRUE(completed) << "Connection: close ends the connection";
  EXPECT_THAT(reply, HasSubstr("\"version\":\"0.1.0\""));
  EXPECT_THAT(reply, HasSubstr("{\"authenticated\":false}"));
  EXPECT_EQ(reply.rfind("HTTP/1.1 200 OK", 0), 0u);
}

TEST_F(ServerTest, MalformedRequestsGet4xxThenClose) {
  StartServer();
  bool completed = false;
  std::string reply = testing::RawExchange(server_->port(), "BLAH\r\n\r\n", 10s, false, &completed);
  EXPECT_TRUE(completed);
  EXPECT_EQ(reply.rfind("HTTP/1.1 400", 0), 0u) << reply;
  EXPECT_THAT(reply, HasSubstr("INVALID_ARGUMENT"));

  reply = testing::RawExchange(server_->port(),
                               "POST /api/v1/login HTTP/1.1\r\nHost: x\r\n"
                               "Content-Type: application/json\r\nContent-Length: 100000\r\n\r\n{",
                               10s, false, &completed);
  EXPECT_TRUE(completed);
  EXPECT_EQ(reply.rfind("HTTP/1.1 413", 0), 0u) << reply;
  EXPECT_THAT(reply, HasSubstr("PAYLOAD_TOO_LARGE"));

  reply = testing::RawExchange(
      server_->port(),
      "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(10000, 'a') + "\r\n\r\n", 10s, false,
      &completed);
  EXPECT_TRUE(completed);
  EXPECT_EQ(reply.rfind("HTTP/1.1 431", 0), 0u) << reply;
}

TEST_F(ServerTest, OriginRule) {
  const std::vector<std::string> extra = {"http://gcs.local:8080"};
  EXPECT_TRUE(OriginAllowed("", "127.0.0.1:8080", extra));
  EXPECT_TRUE(OriginAllowed("http://127.0.0.1:8080", "127.0.0.1:8080", extra));
  EXPECT_TRUE(OriginAllowed("http://localhost:5173", "127.0.0.1:8080", extra));
  EXPECT_TRUE(OriginAllowed("http://127.0.0.1:5173", "127.0.0.1:8080", extra));
  EXPECT_TRUE(OriginAllowed("http://[::1]:1", "127.0.0.1:8080", extra));
  EXPECT_TRUE(OriginAllowed("http://10.0.0.5:8080", "10.0.0.5:8080", extra)) << "own origin";
  EXPECT_TRUE(OriginAllowed("HTTP://GCS.local:8080", "10.0.0.5:8080", extra));
  EXPECT_FALSE(OriginAllowed("http://evil.com", "127.0.0.1:8080", extra));
  EXPECT_FALSE(OriginAllowed("http://localhost.evil.com", "127.0.0.1:8080", extra));
  EXPECT_FALSE(OriginAllowed("http://127.0.0.1.evil.com:80", "127.0.0.1:8080", extra));
  EXPECT_FALSE(OriginAllowed("https://evil.com:8080", "127.0.0.1:8080", extra));
  EXPECT_FALSE(OriginAllowed("null", "127.0.0.1:8080", extra));
  EXPECT_FALSE(OriginAllowed("http://localhost:", "127.0.0.1:8080", extra));
}

TEST_F(ServerTest, UpgradeWithoutCredentialsIs401) {
  StartServer();
  WsClient client;
  EXPECT_EQ(client.Connect(server_->port(), {{"Origin", "http://127.0.0.1:1"}}),
            websocket::error::upgrade_declined);
  EXPECT_EQ(client.handshake_status(), 401u);
  WsClient wrong;
  EXPECT_EQ(wrong.Connect(server_->port(), {{"Authorization", "Bearer 00"}}),
            websocket::error::upgrade_declined);
  EXPECT_EQ(wrong.handshake_status(), 401u);
}

TEST_F(ServerTest, UpgradeFromAForeignOriginIs403) {
  StartServer();
  WsClient client;
  Headers headers = Bearer();
  headers.emplace_back("Origin", "http://evil.example");
  EXPECT_EQ(client.Connect(server_->port(), headers), websocket::error::upgrade_declined);
  EXPECT_EQ(client.handshake_status(), 403u);
}

TEST_F(ServerTest, CookieSessionAndOwnOriginAreAccepted) {
  StartServer();
  const std::string session = *auth_.Login(kToken);
  WsClient client;
  EXPECT_FALSE(client.Connect(server_->port(),
                              {{"Cookie", "cartomatic_session=" + session},
                               {"Origin", "http://127.0.0.1:" + std::to_string(server_->port())}}));
  EXPECT_FALSE(client.Send(R"({"type":"ping"})"));
  WsMessage pong;
  ASSERT_FALSE(client.Read(&pong));
  EXPECT_EQ(json::parse(pong.data), json({{"type", "pong"}}));
  EXPECT_FALSE(client.Close());
}

TEST_F(ServerTest, UpgradeElsewhereIsARegularRequest) {
  StartServer();
  WsClient client;
  EXPECT_EQ(client.Connect(server_->port(), Bearer(), testing::kHangGuard, "/api/v1/nope"),
            websocket::error::upgrade_declined);
  EXPECT_EQ(client.handshake_status(), 404u);
}

TEST_F(ServerTest, SubscribeSendsHelloTilesThenFleet) {
  backend_.AddMission("finished");
  const int64_t mission = backend_.AddMission("running");
  backend_.AddTile(mission, {0, 0, 1, 0.05f, 1.0f, 10});
  backend_.AddTile(mission, {1, 0, 2, 0.05f, 2.0f, 20});
  backend_.AddTile(mission, {2, 0, 3, 0.05f, 3.0f, 30});
  backend_.SetFleet({{"t", 4.0}, {"robots", json::array()}});
  StartServer();

  WsClient client;
  const json hello = Subscribe(client, R"({"type":"subscribe","mission":2,"tiles_since":1})");
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["mission"]["id"], 2);
  std::vector<uint64_t> versions;
  for (int i = 0; i < 2; ++i) {
    WsMessage frame;
    ASSERT_FALSE(client.Read(&frame));
    ASSERT_TRUE(frame.binary);
    auto parsed = testing::ParseTileFrame(frame.data);
    ASSERT_TRUE(parsed);
    EXPECT_EQ(parsed->mission, 2u);
    for (const FakeTile& tile : parsed->tiles) versions.push_back(tile.version);
  }
  EXPECT_EQ(versions, (std::vector<uint64_t>{2, 3})) << "only versions above tiles_since";
  WsMessage fleet;
  ASSERT_FALSE(client.Read(&fleet));
  EXPECT_FALSE(fleet.binary);
  EXPECT_EQ(json::parse(fleet.data)["type"], "fleet");

  // Live messages follow.
  server_->hub().PublishText(R"({"type":"event","event":{}})");
  WsMessage event;
  ASSERT_FALSE(client.Read(&event));
  EXPECT_EQ(json::parse(event.data)["type"], "event");
}

TEST_F(ServerTest, SubscribeErrorsAreReportedAndTheSocketStaysOpen) {
  StartServer();
  WsClient client;
  ASSERT_FALSE(client.Connect(server_->port(), Bearer()));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"type":"subscribe","mission":9})", "not found"},
      {R"({"type":"subscribe","mission":"x"})", "field 'mission'"},
      {R"({"type":"subscribe","tiles_since":-1})", "field 'tiles_since'"},
      {"{nope", "malformed JSON"},
      {"[1,2]", "field 'type'"},
      {R"({"type":"dance"})", "unknown message type 'dance'"},
  };
  for (const auto& [request, expected] : cases) {
    SCOPED_TRACE(request);
    ASSERT_FALSE(client.Send(request));
    WsMessage reply;
    ASSERT_FALSE(client.Read(&reply));
    const json parsed = json::parse(reply.data);
    EXPECT_EQ(parsed["type"], "error");
    EXPECT_THAT(parsed["message"].get<std::string>(), HasSubstr(expected));
  }
  ASSERT_FALSE(client.SendBinary("\x01\x02"));
  WsMessage reply;
  ASSERT_FALSE(client.Read(&reply));
  EXPECT_THAT(reply.data, HasSubstr("binary messages are not accepted"));
  // Still open.
  ASSERT_FALSE(client.Send(R"({"type":"ping"})"));
  ASSERT_FALSE(client.Read(&reply));
  EXPECT_EQ(json::parse(reply.data), json({{"type", "pong"}}));
}

TEST_F(ServerTest, OversizedMessageClosesWith1009) {
  StartServer();
  WsClient client;
  ASSERT_FALSE(client.Connect(server_->port(), Bearer()));
  ASSERT_FALSE(client.Send(R"({"type":"ping","pad":")" + std::string(5000, 'x') + "\"}"));
  WsMessage reply;
  const beast::error_code ec = client.Read(&reply);
  EXPECT_EQ(ec, websocket::error::closed);
  EXPECT_EQ(client.close_reason().code, websocket::close_code::too_big);
  // The server is fine.
  WsClient other;
  EXPECT_FALSE(other.Connect(server_->port(), Bearer()));
}

TEST_F(ServerTest, ServerPingsAndDropsSilentClients) {
  ServerOptions options;
  options.ws_ping_interval = 50ms;
  options.ws_idle_timeout = 400ms;
  StartServer(options);

  // A client that reads answers pings by itself and stays connected well past
  // the idle timeout.
  WsClient live;
  ASSERT_FALSE(live.Connect(server_->port(), Bearer()));
  const auto until = std::chrono::steady_clock::now() + 1500ms;
  while (std::chrono::steady_clock::now() < until || live.pings_received() == 0) {
    ASSERT_FALSE(live.Send(R"({"type":"ping"})"));
    WsMessage pong;
    ASSERT_FALSE(live.Read(&pong));
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_GT(live.pings_received(), 0);

  // One that does not read (so does not pong) is closed.
  WsClient silent;
  ASSERT_FALSE(silent.Connect(server_->port(), Bearer()));
  std::this_thread::sleep_for(1000ms);
  WsMessage message;
  EXPECT_TRUE(silent.Read(&message)) << "the server closed the connection";
}

TEST_F(ServerTest, UnsubscribedSessionsReceiveNothing) {
  StartServer();
  WsClient client;
  ASSERT_FALSE(client.Connect(server_->port(), Bearer()));
  // The session exists once the upgrade completed; a ping round trip proves
  // the server processed this connection before we publish.
  ASSERT_FALSE(client.Send(R"({"type":"ping"})"));
  WsMessage reply;
  ASSERT_FALSE(client.Read(&reply));
  server_->hub().PublishFleet(R"({"type":"fleet"})");
  server_->hub().PublishText(R"({"type":"event"})");
  server_->hub().PublishTiles(1, testing::MakeTileFrame(1, {}));
  ASSERT_FALSE(client.Send(R"({"type":"ping"})"));
  ASSERT_FALSE(client.Read(&reply));
  EXPECT_EQ(json::parse(reply.data), json({{"type", "pong"}}));
}

TEST_F(ServerTest, TilesGoOnlyToTheirMission) {
  backend_.AddMission("finished");
  backend_.AddMission("running");
  StartServer();
  WsClient one;
  WsClient two;
  EXPECT_EQ(Subscribe(one, R"({"type":"subscribe","mission":1})")["mission"]["id"], 1);
  EXPECT_EQ(Subscribe(two, R"({"type":"subscribe"})")["mission"]["id"], 2) << "default: latest";

  server_->hub().PublishTiles(2, testing::MakeTileFrame(2, {{5, 5, 9, 0.05f, 1.0f, 0}}));
  server_->hub().PublishText(R"({"type":"marker"})");

  WsMessage first;
  ASSERT_FALSE(one.Read(&first));
  EXPECT_FALSE(first.binary) << "mission 1's client skips mission 2's tiles";
  EXPECT_EQ(json::parse(first.data)["type"], "marker");

  ASSERT_FALSE(two.Read(&first));
  ASSERT_TRUE(first.binary);
  EXPECT_EQ(testing::ParseTileFrame(first.data)->tiles.at(0).version, 9u);
  ASSERT_FALSE(two.Read(&first));
  EXPECT_EQ(json::parse(first.data)["type"], "marker");
}

// A client that stops reading gets the fleet state coalesced: far fewer frames
// than published, ending with the newest one.
TEST_F(ServerTest, SlowClientGetsFewerButNewestFleetFrames) {
  StartServer();
  WsClient slow;
  slow.SetReceiveBuffer(4096);
  Subscribe(slow);

  constexpr int kPublished = 1000;
  const std::string padding(16 * 1024, 'p');  // Large frames fill the socket buffers early.
  for (int seq = 0; seq < kPublished; ++seq) {
    server_->hub().PublishFleet(json{{"type", "fleet"}, {"seq", seq}, {"pad", padding}}.dump());
  }
  int received = 0;
  int last = -1;
  while (last != kPublished - 1) {
    WsMessage message;
    ASSERT_FALSE(slow.Read(&message)) << "after " << received << " frames, last seq " << last;
    const json parsed = json::parse(message.data);
    ASSERT_EQ(parsed["type"], "fleet");
    const int seq = parsed["seq"].get<int>();
    EXPECT_GT(seq, last) << "in order, never an older one after a newer";
    last = seq;
    ++received;
  }
  EXPECT_EQ(last, kPublished - 1);
  EXPECT_LT(received, kPublished / 2) << "coalesced";
}

// Events are never dropped: a client too far behind on them is disconnected
// and the others carry on.
TEST_F(ServerTest, ClientBehindOnEventsIsDisconnected) {
  ServerOptions options;
  options.ws_write_queue_limit = 8;
  options.log_client_errors = false;
  StartServer(options);
  WsClient slow;
  slow.SetReceiveBuffer(4096);
  Subscribe(slow);
  WsClient fast;
  Subscribe(fast);

  // The fast client reads each event before the next is published, so only
  // the slow one falls behind.
  const std::string padding(16 * 1024, 'e');
  for (int i = 0; i < 2000; ++i) {
    server_->hub().PublishText(json{{"type", "event"}, {"i", i}, {"pad", padding}}.dump());
    WsMessage message;
    ASSERT_FALSE(fast.Read(&message)) << i;
    ASSERT_EQ(json::parse(message.data)["i"], i);
  }
  // The slow one drains what reached its socket, then finds it closed.
  int slow_got = 0;
  beast::error_code ec;
  for (;;) {
    WsMessage message;
    ec = slow.Read(&message);
    if (ec) break;
    ++slow_got;
  }
  EXPECT_NE(ec, beast::error::timeout);
  EXPECT_LT(slow_got, 2000);
}

// Issue 18: the replies to `subscribe` count against the client's queue cap.
// A client that sends subscribes and never reads is disconnected before the
// server holds more than a bounded amount for it (measured as this process's
// resident memory: the server runs in it).
size_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<size_t>(sysconf(_SC_PAGESIZE));
}

TEST_F(ServerTest, NonReadingSubscriberCannotGrowTheServer) {
  ServerOptions options;
  options.log_client_errors = false;
  StartServer(options);
  backend_.AddMission("finished");  // The hello names it.
  WsClient greedy;
  greedy.SetReceiveBuffer(4096);
  Subscribe(greedy);
  const size_t before = ResidentBytes();
  constexpr int kSubscribes = 60000;
  int sent = 0;
  for (; sent < kSubscribes; ++sent) {
    if (greedy.Send(R"({"type":"subscribe","tiles_since":0})", 5s)) break;
  }
  // Let the server read what is on the wire.
  std::this_thread::sleep_for(500ms);
  const size_t after = ResidentBytes();
  const double grown_mb = (static_cast<double>(after) - static_cast<double>(before)) / 1e6;
  std::printf("subscribes sent %d, resident before %.1f MB after %.1f MB (+%.1f MB)\n", sent,
              static_cast<double>(before) / 1e6, static_cast<double>(after) / 1e6, grown_mb);
  EXPECT_LT(grown_mb, 3.0) << "before the fix: +6.2 MB for 40000 subscribes, never cut";
  // It was disconnected: it drains what reached its socket, then finds it closed.
  beast::error_code ec;
  int got = 0;
  for (; got < kSubscribes; ++got) {
    WsMessage message;
    if ((ec = greedy.Read(&message, 5s))) break;
  }
  EXPECT_NE(ec, beast::error::timeout);
  EXPECT_LT(got, kSubscribes);
}

// harden5's leftover: each subscribe built a snapshot of the mission under the
// station's lock, so a client sending them in a loop kept the station busy
// for itself alone. Now a client gets its burst (ServerOptions
// ws_subscribe_burst), then an error per subscribe beyond the rate, and no
// snapshot is built for those; once it waits, it is served again.
TEST_F(ServerTest, SubscribeStormBuildsOnlyTheBudgetedSnapshots) {
  ServerOptions options;
  options.log_client_errors = false;
  options.ws_subscribe_burst = 4;
  options.ws_subscribe_per_second = 1.0;
  StartServer(options);
  backend_.AddMission("finished");
  WsClient client;
  ASSERT_FALSE(client.Connect(server_->port(), Bearer()));
  constexpr int kSubscribes = 40;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kSubscribes; ++k) ASSERT_FALSE(client.Send(R"({"type":"subscribe"})"));
  int hellos = 0, refusals = 0;
  std::string refusal;
  while (hellos + refusals < kSubscribes) {
    WsMessage message;
    ASSERT_FALSE(client.Read(&message));
    if (message.binary) continue;
    const json parsed = json::parse(message.data, nullptr, false);
    if (parsed.value("type", "") == "hello") ++hellos;
    if (parsed.value("type", "") == "error") {
      EXPECT_EQ(parsed["code"], "RESOURCE_EXHAUSTED") << parsed.dump();
      refusal = parsed["message"];
      ++refusals;
    }
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The burst, plus what the rate allows over the time the storm took (a loaded
  // machine stretches it; the bound stretches with it).
  const int allowed = 4 + static_cast<int>(std::ceil(elapsed * 1.0));
  std::printf("%d subscribes in %.2f s: %d served, %d refused; '%s'\n", kSubscribes, elapsed,
              hellos, refusals, refusal.c_str());
  EXPECT_GE(hellos, 4);
  EXPECT_LE(hellos, allowed);
  EXPECT_EQ(backend_.subscriptions(), hellos) << "a refused subscribe built a snapshot";
  EXPECT_THAT(refusal, HasSubstr("too many subscribes: at most 4 at once, then 1 per second"));
  // The client is still connected and served after waiting for a token.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  ASSERT_FALSE(client.Send(R"({"type":"subscribe"})"));
  EXPECT_TRUE(ReadUntilType(client, "hello").has_value());
}

TEST_F(ServerTest, StopReturnsWithConnectedClients) {
  StartServer();
  WsClient reading;
  Subscribe(reading);
  WsClient stuck;
  stuck.SetReceiveBuffer(4096);
  Subscribe(stuck);
  WsClient idle;
  ASSERT_FALSE(idle.Connect(server_->port(), Bearer()));
  const std::string padding(64 * 1024, 's');
  for (int i = 0; i < 50; ++i) server_->hub().PublishText(json{{"pad", padding}}.dump());
  // Let the stuck client's socket fill up.
  while (true) {
    WsMessage message;
    ASSERT_FALSE(reading.Read(&message));
    if (message.data.size() > padding.size()) break;
  }

  // The idle client reads during Stop() and so gets a polite going-away close.
  beast::error_code idle_ec;
  std::thread idle_reader([&] {
    WsMessage message;
    idle_ec = idle.Read(&message);
  });
  const auto start = std::chrono::steady_clock::now();
  server_->Stop();
  const auto took = std::chrono::steady_clock::now() - start;
  idle_reader.join();
  EXPECT_LT(took, 5s);
  EXPECT_EQ(idle_ec, websocket::error::closed);
  EXPECT_EQ(idle.close_reason().code, websocket::close_code::going_away);
  // New connections are refused.
  WsClient late;
  EXPECT_TRUE(late.Connect(server_->port(), Bearer(), 5s));
}

// --- Issue 19: the Foxglove session on the shared WebSocket base
// (ws_session_base.h): its handshake, the 1009 limit, pings and the idle
// timeout, and the polite close, as the live socket's above. ---
Headers FoxgloveHeaders() {
  Headers h = Bearer();
  h.emplace_back("Sec-WebSocket-Protocol", "foxglove.websocket.v1");
  return h;
}

TEST_F(ServerTest, FoxgloveSessionGreetsAndAnswersOnTheSharedBase) {
  StartServer();
  WsClient client;
  ASSERT_FALSE(
      client.Connect(server_->port(), FoxgloveHeaders(), testing::kHangGuard, "/foxglove"));
  const std::optional<json> info = [&]() -> std::optional<json> {
    WsMessage m;
    if (client.Read(&m) || m.binary) return std::nullopt;
    return json::parse(m.data, nullptr, false);
  }();
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->value("op", ""), "serverInfo");
  // A bad client message is answered with a status, and the socket stays open.
  ASSERT_FALSE(client.Send(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":999}]})"));
  bool got_status = false;
  for (int i = 0; i < 10 && !got_status; ++i) {
    WsMessage m;
    ASSERT_FALSE(client.Read(&m));
    const json j = json::parse(m.data, nullptr, false);
    if (!m.binary && j.is_object() && j.value("op", "") == "status") {
      got_status = true;
      EXPECT_THAT(j.value("message", ""), ::testing::HasSubstr("not advertised"));
    }
  }
  EXPECT_TRUE(got_status);
  // Without the subprotocol: 400.
  WsClient plain;
  EXPECT_TRUE(plain.Connect(server_->port(), Bearer(), testing::kHangGuard, "/foxglove"));
  EXPECT_EQ(plain.handshake_status(), 400u);
}

TEST_F(ServerTest, FoxgloveOversizedMessageClosesWith1009) {
  StartServer();
  WsClient client;
  ASSERT_FALSE(
      client.Connect(server_->port(), FoxgloveHeaders(), testing::kHangGuard, "/foxglove"));
  ASSERT_FALSE(client.Send(R"({"op":"unsubscribe","pad":")" + std::string(5000, 'x') + "\"}"));
  beast::error_code ec;
  for (int i = 0; i < 10 && !ec; ++i) {  // serverInfo (and advertise) come first.
    WsMessage m;
    ec = client.Read(&m);
  }
  EXPECT_EQ(ec, websocket::error::closed);
  EXPECT_EQ(client.close_reason().code, websocket::close_code::too_big);
}

TEST_F(ServerTest, FoxgloveServerPingsDropsSilentClientsAndClosesPolitely) {
  ServerOptions options;
  options.ws_ping_interval = 50ms;
  options.ws_idle_timeout = 400ms;
  StartServer(options);
  WsClient live;
  ASSERT_FALSE(live.Connect(server_->port(), FoxgloveHeaders(), testing::kHangGuard, "/foxglove"));
  WsMessage info;
  ASSERT_FALSE(live.Read(&info));
  // Reading answers pings by itself: the client stays connected past the
  // idle timeout (each Read waits for the next status reply).
  const auto until = std::chrono::steady_clock::now() + 1500ms;
  while (std::chrono::steady_clock::now() < until || live.pings_received() == 0) {
    ASSERT_FALSE(live.Send(R"({"op":"unsubscribe","subscriptionIds":[7]})"));
    ASSERT_FALSE(live.Send("not json"));
    WsMessage status;
    ASSERT_FALSE(live.Read(&status));
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_GT(live.pings_received(), 0);

  // From now on the live client reads on a thread of its own (answering
  // pings), while one that does not read is closed.
  beast::error_code live_ec;
  std::thread reader([&] {
    WsMessage message;
    while (!(live_ec = live.Read(&message))) {
    }
  });
  WsClient silent;
  const beast::error_code connect_ec =
      silent.Connect(server_->port(), FoxgloveHeaders(), testing::kHangGuard, "/foxglove");
  EXPECT_FALSE(connect_ec);
  std::this_thread::sleep_for(1000ms);
  WsMessage m;
  beast::error_code silent_ec;
  for (int i = 0; i < 10 && !silent_ec && !connect_ec; ++i) silent_ec = silent.Read(&m);
  EXPECT_TRUE(silent_ec) << "the server closed the silent connection";

  // Stop(): the reading client gets a going-away close.
  server_->Stop();
  reader.join();
  EXPECT_EQ(live_ec, websocket::error::closed);
  EXPECT_EQ(live.close_reason().code, websocket::close_code::going_away);
}

}  // namespace
}  // namespace cartomatic::gcs
