#include "shared/http/http_client.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <thread>

namespace cartomatic::http {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

using ServerRequest = beast::http::request<beast::http::string_body>;
using ServerResponse = beast::http::response<beast::http::string_body>;

// A blocking HTTP server on 127.0.0.1 that serves one connection on its own
// thread: it reads one request and sends what `answer` makes of it, or, when
// `answer` gives nothing, keeps the connection open until the client hangs up.
class OneRequestServer {
 public:
  using Answer = std::function<std::optional<ServerResponse>(const ServerRequest&)>;

  explicit OneRequestServer(Answer answer)
      : acceptor_(ioc_, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0)),
        port_(acceptor_.local_endpoint().port()),
        thread_([this, answer = std::move(answer)] { Serve(answer); }) {}
  ~OneRequestServer() { Join(); }

  uint16_t port() const { return port_; }

  // Waits for the connection to end; then request() is what the server read.
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  const ServerRequest& request() const { return request_; }

 private:
  void Serve(const Answer& answer) {
    beast::error_code ec;
    tcp::socket socket(ioc_);
    acceptor_.accept(socket, ec);
    if (ec) return;
    beast::flat_buffer buffer;
    beast::http::read(socket, buffer, request_, ec);
    if (ec) return;
    if (std::optional<ServerResponse> response = answer(request_)) {
      response->version(request_.version());
      response->keep_alive(false);
      response->prepare_payload();
      beast::http::write(socket, *response, ec);
      socket.shutdown(tcp::socket::shutdown_send, ec);
    }
    // Until the client closes (after the answer, or when it gives up waiting).
    char byte;
    while (!ec) socket.read_some(net::buffer(&byte, 1), ec);
  }

  net::io_context ioc_;
  tcp::acceptor acceptor_;  // Used by the server thread only, once it runs.
  const uint16_t port_;
  ServerRequest request_;  // Written by the server thread before Join() returns.
  std::thread thread_;
};

ServerResponse Response(beast::http::status status, std::string content_type, std::string body) {
  ServerResponse response(status, 11);
  if (!content_type.empty()) response.set(beast::http::field::content_type, content_type);
  response.body() = std::move(body);
  return response;
}

TEST(HttpFetchTest, GetSendsTargetHostAndHeadersAndReturnsTheReply) {
  OneRequestServer server([](const ServerRequest&) {
    return Response(beast::http::status::ok, "application/json", R"({"ok":true})");
  });
  HttpClientRequest request;
  request.target = "/api/v1/health?verbose=1";
  request.headers = {{"Authorization", "Bearer 0123"}};
  Result<HttpClientReply> reply = HttpFetch("127.0.0.1", server.port(), request, 10s);
  server.Join();

  ASSERT_TRUE(reply.ok()) << reply.status().ToString();
  EXPECT_EQ(reply->status, 200);
  EXPECT_EQ(reply->content_type, "application/json");
  EXPECT_EQ(reply->body, R"({"ok":true})");

  const ServerRequest& got = server.request();
  EXPECT_EQ(got.method(), beast::http::verb::get);
  EXPECT_EQ(got.target(), "/api/v1/health?verbose=1");
  EXPECT_EQ(got.version(), 11u);
  EXPECT_EQ(got[beast::http::field::host], "127.0.0.1:" + std::to_string(server.port()));
  EXPECT_EQ(got[beast::http::field::authorization], "Bearer 0123");
  EXPECT_EQ(got.body(), "");
  EXPECT_EQ(got.count(beast::http::field::content_type), 0u) << "no body, no content type";
}

TEST(HttpFetchTest, PostSendsTheBodyWithItsContentType) {
  OneRequestServer server([](const ServerRequest& request) {
    return Response(beast::http::status::created, "text/plain", "got " + request.body());
  });
  HttpClientRequest request;
  request.method = "POST";
  request.target = "/api/v1/missions";
  request.body = R"({"robots":3})";
  Result<HttpClientReply> reply = HttpFetch("127.0.0.1", server.port(), request, 10s);
  server.Join();

  ASSERT_TRUE(reply.ok()) << reply.status().ToString();
  EXPECT_EQ(reply->status, 201);
  EXPECT_EQ(reply->body, R"(got {"robots":3})");
  const ServerRequest& got = server.request();
  EXPECT_EQ(got.method(), beast::http::verb::post);
  EXPECT_EQ(got[beast::http::field::content_type], "application/json");
  EXPECT_EQ(got[beast::http::field::content_length], "12");
  EXPECT_EQ(got.body(), R"({"robots":3})");
}

TEST(HttpFetchTest, AnHttpErrorStatusIsAReplyNotAnError) {
  OneRequestServer server([](const ServerRequest&) {
    return Response(beast::http::status::not_found, "",
                    R"({"error":{"code":"NOT_FOUND","message":"no mission 7"}})");
  });
  HttpClientRequest request;
  request.target = "/api/v1/missions/7";
  Result<HttpClientReply> reply = HttpFetch("127.0.0.1", server.port(), request, 10s);
  server.Join();

  ASSERT_TRUE(reply.ok()) << reply.status().ToString();
  EXPECT_EQ(reply->status, 404);
  EXPECT_EQ(reply->content_type, "") << "absent header";
  EXPECT_THAT(reply->body, HasSubstr("no mission 7"));
}

TEST(HttpFetchTest, ASilentServerIsADeadlineNamingTheRequest) {
  OneRequestServer server([](const ServerRequest&) { return std::nullopt; });
  HttpClientRequest request;
  request.target = "/api/v1/fleet";
  const auto start = std::chrono::steady_clock::now();
  Result<HttpClientReply> reply = HttpFetch("127.0.0.1", server.port(), request, 200ms);
  const auto waited = std::chrono::steady_clock::now() - start;
  server.Join();

  ASSERT_FALSE(reply.ok());
  EXPECT_EQ(reply.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_THAT(reply.status().message(),
              HasSubstr("GET /api/v1/fleet to 127.0.0.1:" + std::to_string(server.port())));
  EXPECT_THAT(reply.status().message(), HasSubstr("no answer within 200 ms"));
  EXPECT_GE(waited, 200ms);
  EXPECT_LT(waited, 5s);
}

TEST(FreeLoopbackPortTest, GivesAPortThatCanBeBoundOnTheLoopback) {
  Result<uint16_t> port = FreeLoopbackPort();
  ASSERT_TRUE(port.ok()) << port.status().message();
  EXPECT_GT(*port, 0);
  net::io_context ioc;
  tcp::acceptor acceptor(ioc);
  beast::error_code ec;
  acceptor.open(tcp::v4(), ec);
  ASSERT_FALSE(ec) << ec.message();
  acceptor.bind(tcp::endpoint(net::ip::make_address("127.0.0.1"), *port), ec);
  EXPECT_FALSE(ec) << "port " << *port << ": " << ec.message();
}

TEST(HttpFetchTest, NobodyListeningIsUnavailableNamingHostAndPort) {
  // A port that was free a moment ago and has no listener now.
  Result<uint16_t> free_port = FreeLoopbackPort();
  ASSERT_TRUE(free_port.ok()) << free_port.status().message();
  const uint16_t port = *free_port;
  Result<HttpClientReply> reply = HttpFetch("127.0.0.1", port, HttpClientRequest{}, 10s);
  ASSERT_FALSE(reply.ok());
  EXPECT_EQ(reply.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(reply.status().message(), HasSubstr("127.0.0.1:" + std::to_string(port)));
}

}  // namespace
}  // namespace cartomatic::http
