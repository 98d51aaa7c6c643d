// Blocking test clients with deadlines for the server tests: a Beast
// WebSocket client and a raw TCP exchange. Each operation runs the client's
// own io_context for at most its timeout, so a server bug fails a test
// instead of hanging it.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_TESTING_TEST_CLIENTS_H_
#define CARTOMATIC_GCS_SERVER_HTTP_TESTING_TEST_CLIENTS_H_

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cartomatic::gcs::testing {

using Headers = std::vector<std::pair<std::string, std::string>>;
inline constexpr std::chrono::milliseconds kHangGuard{20000};

struct WsMessage {
  bool binary = false;
  std::string data;
};

// Not thread-safe; one test thread drives it.
class WsClient {
 public:
  WsClient();
  ~WsClient();

  // Call before Connect: a small receive buffer makes a non-reading client
  // back-pressure the server quickly.
  void SetReceiveBuffer(int bytes);

  // Connects to 127.0.0.1:port and upgrades at /api/v1/live with `headers`
  // added. On a refused upgrade the error is websocket::error::upgrade_declined
  // and handshake_status() holds the HTTP status.
  boost::beast::error_code Connect(uint16_t port, const Headers& headers,
                                   std::chrono::milliseconds timeout = kHangGuard,
                                   const std::string& target = "/api/v1/live");
  unsigned handshake_status() const { return response_.result_int(); }

  boost::beast::error_code Send(const std::string& text,
                                std::chrono::milliseconds timeout = kHangGuard);
  boost::beast::error_code SendBinary(const std::string& data,
                                      std::chrono::milliseconds timeout = kHangGuard);
  boost::beast::error_code Read(WsMessage* out, std::chrono::milliseconds timeout = kHangGuard);
  boost::beast::error_code Close(std::chrono::milliseconds timeout = kHangGuard);

  boost::beast::websocket::close_reason close_reason() const { return ws_.reason(); }
  int pings_received() const { return pings_; }

 private:
  template <typename Start>
  boost::beast::error_code Run(Start start, std::chrono::milliseconds timeout);

  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::websocket::response_type response_;
  boost::beast::flat_buffer buffer_;
  int pings_ = 0;
};

// Connects to 127.0.0.1:port, writes `bytes`, optionally half-closes, then
// reads until the server closes or `timeout`. Returns what the server sent;
// *completed tells whether the server closed before the timeout.
std::string RawExchange(uint16_t port, const std::string& bytes, std::chrono::milliseconds timeout,
                        bool half_close = true, bool* completed = nullptr);

}  // namespace cartomatic::gcs::testing

#endif  // CARTOMATIC_GCS_SERVER_HTTP_TESTING_TEST_CLIENTS_H_
