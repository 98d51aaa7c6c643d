// The station client against a scripted HTTP server on the loopback: what it
// sends (method, path, bearer token, body) and how it reads the replies the
// station documents (docs/api.md), errors included.
#include "shared/gcs_client/station_client.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "shared/io/file_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::gcs_client {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

struct Recorded {
  std::string method, target, authorization, body;
};

// Answers each connection with the next scripted (status, body), in order.
class ScriptedServer {
 public:
  ScriptedServer() {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof addr;
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    EXPECT_EQ(listen(fd_, 8), 0);
    EXPECT_EQ(getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len), 0);
    port_ = ntohs(addr.sin_port);
  }
  ~ScriptedServer() {
    shutdown(fd_, SHUT_RDWR);
    close(fd_);
    if (thread_.joinable()) thread_.join();
  }

  // Serves the replies queued so far, one connection each, on a thread.
  void Serve(std::vector<std::pair<int, std::string>> replies) {
    thread_ = std::thread([this, replies = std::move(replies)] {
      for (const auto& [status, body] : replies) ServeOne(status, body);
    });
  }
  void Join() { thread_.join(); }

  uint16_t port() const { return port_; }
  std::vector<Recorded> requests;

 private:
  void ServeOne(int status, const std::string& body) {
    const int c = accept(fd_, nullptr, nullptr);
    if (c < 0) return;
    std::string in;
    char buf[4096];
    size_t header_end = std::string::npos;
    size_t length = 0;
    while (true) {
      const ssize_t n = read(c, buf, sizeof buf);
      if (n <= 0) break;
      in.append(buf, static_cast<size_t>(n));
      if (header_end == std::string::npos &&
          (header_end = in.find("\r\n\r\n")) != std::string::npos) {
        const std::string lower = Lower(in.substr(0, header_end));
        const size_t cl = lower.find("content-length:");
        if (cl != std::string::npos) length = std::stoul(in.substr(cl + 15));
      }
      if (header_end != std::string::npos && in.size() >= header_end + 4 + length) break;
    }
    Recorded r;
    const std::string head = in.substr(0, header_end);
    const size_t sp1 = head.find(' '), sp2 = head.find(' ', sp1 + 1);
    r.method = head.substr(0, sp1);
    r.target = head.substr(sp1 + 1, sp2 - sp1 - 1);
    const size_t auth = Lower(head).find("authorization: ");
    if (auth != std::string::npos) {
      r.authorization = head.substr(auth + 15, head.find("\r\n", auth) - auth - 15);
    }
    r.body = in.substr(header_end + 4);
    requests.push_back(r);
    const std::string out =
        "HTTP/1.1 " + std::to_string(status) +
        " X\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
        "\r\nConnection: close\r\n\r\n" + body;
    (void)!write(c, out.data(), out.size());
    close(c);
  }
  static std::string Lower(std::string s) {
    for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
  }

  int fd_ = -1;
  uint16_t port_ = 0;
  std::thread thread_;
};

constexpr const char* kRunning =
    R"({"id": 3, "state": "running", "robots": [0, 1, 2], "time_limit_s": 900,
        "strategy": "minpos", "created_wall_ms": 1, "started_t": 12.5, "ended_t": null,
        "elapsed_s": 0, "end_reason": null, "explored_m2": 0, "coverage": null})";
constexpr const char* kAborted =
    R"({"id": 3, "state": "aborted", "robots": [0, 1, 2], "time_limit_s": 900,
        "strategy": "", "started_t": 12.5, "ended_t": 52.5, "end_reason": "aborted",
        "coverage": 0.43})";

StationClient Client(const ScriptedServer& server) {
  return StationClient(StationAddress{"127.0.0.1", server.port(), "t0ken"});
}

TEST(StationClient, StartsAMissionAndReadsTheStationsMission) {
  ScriptedServer server;
  server.Serve({{201, kRunning}});
  const Result<StationMission> m = Client(server).StartMission(
      {.robots = 3, .time_limit = std::chrono::seconds(900), .strategy = "minpos"});
  server.Join();
  ASSERT_THAT(m, IsOk());
  EXPECT_EQ(m->id, 3u);
  EXPECT_EQ(m->state, StationMission::State::kRunning);
  EXPECT_THAT(m->robots, ElementsAre(0, 1, 2));
  EXPECT_EQ(m->time_limit, std::chrono::seconds(900));
  EXPECT_EQ(m->strategy, "minpos");
  EXPECT_EQ(m->started, TimeFromSeconds(12.5));
  EXPECT_FALSE(m->ended.has_value());
  EXPECT_FALSE(m->coverage.has_value());

  ASSERT_EQ(server.requests.size(), 1u);
  const Recorded& r = server.requests[0];
  EXPECT_EQ(r.method, "POST");
  EXPECT_EQ(r.target, "/api/v1/missions");
  EXPECT_EQ(r.authorization, "Bearer t0ken");
  EXPECT_EQ(nlohmann::json::parse(r.body),
            nlohmann::json({{"robots", 3}, {"time_limit_s", 900.0}, {"strategy", "minpos"}}));
}

TEST(StationClient, AbortsGetsListsAndDownloads) {
  ScriptedServer server;
  server.Serve({{200, kAborted},
                {200, kAborted},
                {200, std::string(R"({"missions": [)") + kAborted + "]}"},
                {200, std::string(R"({"missions": [)") + kRunning + "," + kAborted + "]}"},
                {200, "PK\x03\x04zip bytes"}});
  const StationClient client = Client(server);
  const Result<StationMission> aborted = client.AbortMission(3);
  const Result<StationMission> got = client.GetMission(3);
  const Result<std::optional<StationMission>> none = client.RunningMission();
  const Result<std::optional<StationMission>> running = client.RunningMission();
  const Result<std::string> bundle = client.DownloadBundle(3);
  server.Join();

  ASSERT_THAT(aborted, IsOk());
  EXPECT_EQ(aborted->state, StationMission::State::kAborted);
  EXPECT_EQ(aborted->end, MissionEnd::kAborted);
  EXPECT_EQ(aborted->ended, TimeFromSeconds(52.5));
  EXPECT_EQ(aborted->coverage, 0.43);
  ASSERT_THAT(got, IsOk());
  ASSERT_THAT(none, IsOk());
  EXPECT_FALSE(none->has_value());
  ASSERT_THAT(running, IsOk());
  ASSERT_TRUE(running->has_value());
  EXPECT_EQ((*running)->state, StationMission::State::kRunning);
  ASSERT_THAT(bundle, IsOk());
  EXPECT_EQ(*bundle, "PK\x03\x04zip bytes");

  ASSERT_EQ(server.requests.size(), 5u);
  EXPECT_EQ(server.requests[0].method + " " + server.requests[0].target,
            "POST /api/v1/missions/3/abort");
  EXPECT_EQ(server.requests[1].method + " " + server.requests[1].target, "GET /api/v1/missions/3");
  EXPECT_EQ(server.requests[2].target, "/api/v1/missions");
  EXPECT_EQ(server.requests[4].target, "/api/v1/missions/3/bundle.zip");
}

TEST(StationClient, HttpErrorsBecomeStatusesWithTheStationsMessage) {
  ScriptedServer server;
  const std::string unavailable =
      R"({"error": {"code": "UNAVAILABLE", "message": "2 live robots, 3 asked"}})";
  server.Serve({{503, unavailable},
                {409, R"({"error": {"code": "CONFLICT", "message": "a mission is running"}})"},
                {404, "no such mission"},
                {200, R"({"id": "three", "state": "running", "robots": []})"},
                {500, "oops"}});
  const StationClient client = Client(server);
  const Status not_ready = client.StartMission({}).status();
  const Status running = client.StartMission({}).status();
  const Status missing = client.GetMission(9).status();
  const Status malformed = client.GetMission(3).status();
  const Status internal = client.Health();
  server.Join();

  EXPECT_THAT(not_ready, StatusIs(StatusCode::kUnavailable,
                                  HasSubstr("POST /api/v1/missions: HTTP 503 UNAVAILABLE: 2 live "
                                            "robots, 3 asked")));
  EXPECT_THAT(running,
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("a mission is running")));
  EXPECT_THAT(missing, StatusIs(StatusCode::kNotFound, HasSubstr("HTTP 404 no such mission")));
  EXPECT_THAT(malformed, StatusIs(StatusCode::kDataLoss, HasSubstr("field 'id'")));
  EXPECT_THAT(internal, StatusIs(StatusCode::kInternal, HasSubstr("GET /api/v1/health: HTTP 500")));
  EXPECT_EQ(server.requests[0].body, "{}");  // Every field left to the station.
}

TEST(StationClient, NoStationIsUnavailableNamingTheAddress) {
  auto server = std::make_unique<ScriptedServer>();  // Closed before anyone connects.
  const uint16_t port = server->port();
  server.reset();
  const Status s = StationClient(StationAddress{"127.0.0.1", port, ""}).Health();
  EXPECT_THAT(s,
              StatusIs(StatusCode::kUnavailable, HasSubstr("127.0.0.1:" + std::to_string(port))));
}

TEST(StationClient, ReadsTheTokenFileTrimmed) {
  const std::string dir = cartomatic::testing::TempDir();
  EXPECT_THAT(ReadStationToken(dir), StatusIs(StatusCode::kNotFound, HasSubstr("/token")));
  ASSERT_THAT(io::WriteFileAtomically(dir + "/token", "3f9c\n"), IsOk());
  const Result<std::string> token = ReadStationToken(dir);
  ASSERT_THAT(token, IsOk());
  EXPECT_EQ(*token, "3f9c");
}

}  // namespace
}  // namespace cartomatic::gcs_client
