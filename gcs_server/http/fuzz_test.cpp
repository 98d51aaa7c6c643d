// Random and truncated bytes over real sockets: the server answers or hangs
// up, never crashes or wedges, and still serves a valid request afterwards.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "gcs_server/http/server.h"
#include "gcs_server/http/testing/fake_backend.h"
#include "gcs_server/http/testing/test_clients.h"

namespace cartomatic::gcs {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";

std::string ValidRequests(std::mt19937& rng) {
  static const std::vector<std::string> kRequests = {
      "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n",
      "POST /api/v1/login HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
      "Content-Length: 13\r\n\r\n{\"token\":\"a\"}",
      "POST /api/v1/missions HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + std::string(kToken) +
          "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
          "5\r\n{\"rob\r\n7\r\nots\":1}\r\n0\r\n\r\n",
      "GET /api/v1/live HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
      "Authorization: Bearer " +
          std::string(kToken) + "\r\n\r\n\x81\x85\x37\xfa\x21\x3d\x7f\x9f\x4d\x51\x58",
      "GET /../../etc/passwd HTTP/1.0\r\n\r\n",
      "GET / HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n",
      "GET / HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
  };
  return kRequests[rng() % kRequests.size()];
}

TEST(FuzzTest, RandomBytesOverTcpNeverBreakTheServer) {
  testing::FakeBackend backend;
  backend.AddMission("running");
  Authenticator auth(kToken);
  ServerOptions options;
  options.bind_address = "127.0.0.1";
  options.port = 0;
  options.log_client_errors = false;  // Thousands of malformed requests by design.
  Server server(options, backend, auth);
  ASSERT_TRUE(server.Start().ok());

  std::mt19937 rng(7);
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  int iterations = 0;
  int unanswered = 0;
  for (; iterations < 400 && std::chrono::steady_clock::now() < deadline; ++iterations) {
    std::string bytes;
    switch (rng() % 4) {
      case 0: {  // Pure noise.
        bytes.resize(rng() % 2048);
        for (char& c : bytes) c = static_cast<char>(rng());
        break;
      }
      case 1: {  // A valid request cut short.
        bytes = ValidRequests(rng);
        bytes.resize(rng() % (bytes.size() + 1));
        break;
      }
      case 2: {  // A valid request with a few bytes flipped.
        bytes = ValidRequests(rng);
        for (int k = 0; k < 3 && !bytes.empty(); ++k) {
          bytes[rng() % bytes.size()] = static_cast<char>(rng());
        }
        break;
      }
      default:  // Several requests back to back, then noise.
        for (int k = 0; k < 3; ++k) bytes += ValidRequests(rng);
        bytes += std::string(rng() % 64, static_cast<char>(rng()));
        break;
    }
    // Half the time we half-close (the server must notice the end), half the
    // time we just hang up after a moment.
    const bool half_close = rng() % 2 == 0;
    bool completed = false;
    testing::RawExchange(server.port(), bytes, half_close ? 10s : 20ms, half_close, &completed);
    if (half_close && !completed) ++unanswered;
  }
  EXPECT_GT(iterations, 50);
  EXPECT_EQ(unanswered, 0) << "a half-closed connection was left hanging";

  bool completed = false;
  const std::string reply = testing::RawExchange(
      server.port(), "GET /api/v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 10s,
      false, &completed);
  EXPECT_TRUE(completed);
  EXPECT_EQ(reply.rfind("HTTP/1.1 200 OK", 0), 0u) << reply;
  EXPECT_THAT(reply, HasSubstr("\"ok\":true"));
  server.Stop();
}

}  // namespace
}  // namespace cartomatic::gcs
