#include "gcs_server/http/testing/test_clients.h"

#include <array>
#include <boost/asio/connect.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <functional>

namespace cartomatic::gcs::testing {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

WsClient::WsClient() : ws_(ioc_) {
  ws_.control_callback([this](websocket::frame_type kind, beast::string_view) {
    if (kind == websocket::frame_type::ping) ++pings_;
  });
}

WsClient::~WsClient() {
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

template <typename Start>
beast::error_code WsClient::Run(Start start, std::chrono::milliseconds timeout) {
  bool done = false;
  beast::error_code result;
  start([&](beast::error_code ec, auto&&...) {
    result = ec;
    done = true;
  });
  ioc_.restart();
  ioc_.run_for(timeout);
  if (!done) {
    // Abandon the operation: the stream is unusable afterwards, as in a real timeout.
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
    ioc_.restart();
    ioc_.run_for(std::chrono::seconds(2));
    return beast::error::timeout;
  }
  return result;
}

void WsClient::SetReceiveBuffer(int bytes) {
  auto& socket = beast::get_lowest_layer(ws_).socket();
  socket.open(tcp::v4());
  socket.set_option(net::socket_base::receive_buffer_size(bytes));
}

beast::error_code WsClient::Connect(uint16_t port, const Headers& headers,
                                    std::chrono::milliseconds timeout, const std::string& target) {
  const tcp::endpoint endpoint(net::ip::make_address("127.0.0.1"), port);
  beast::error_code ec = Run(
      [&](auto handler) { beast::get_lowest_layer(ws_).socket().async_connect(endpoint, handler); },
      timeout);
  if (ec) return ec;
  ws_.set_option(websocket::stream_base::decorator([headers](websocket::request_type& request) {
    for (const auto& [name, value] : headers) request.set(name, value);
  }));
  const std::string host = "127.0.0.1:" + std::to_string(port);
  return Run([&](auto handler) { ws_.async_handshake(response_, host, target, handler); }, timeout);
}

beast::error_code WsClient::Send(const std::string& text, std::chrono::milliseconds timeout) {
  ws_.text(true);
  return Run([&](auto handler) { ws_.async_write(net::buffer(text), handler); }, timeout);
}

beast::error_code WsClient::SendBinary(const std::string& data, std::chrono::milliseconds timeout) {
  ws_.binary(true);
  return Run([&](auto handler) { ws_.async_write(net::buffer(data), handler); }, timeout);
}

beast::error_code WsClient::Read(WsMessage* out, std::chrono::milliseconds timeout) {
  buffer_.clear();
  beast::error_code ec = Run([&](auto handler) { ws_.async_read(buffer_, handler); }, timeout);
  if (!ec) {
    out->binary = ws_.got_binary();
    out->data = beast::buffers_to_string(buffer_.data());
  }
  return ec;
}

beast::error_code WsClient::Close(std::chrono::milliseconds timeout) {
  return Run([&](auto handler) { ws_.async_close(websocket::close_code::normal, handler); },
             timeout);
}

std::string RawExchange(uint16_t port, const std::string& bytes, std::chrono::milliseconds timeout,
                        bool half_close, bool* completed) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  std::string received;
  bool done = false;
  std::array<char, 4096> chunk{};
  std::function<void()> read_more = [&] {
    socket.async_read_some(net::buffer(chunk), [&](beast::error_code ec, size_t n) {
      received.append(chunk.data(), n);
      if (ec) {
        done = true;
        return;
      }
      read_more();
    });
  };
  socket.async_connect(
      tcp::endpoint(net::ip::make_address("127.0.0.1"), port), [&](beast::error_code ec) {
        if (ec) {
          done = true;
          return;
        }
        net::async_write(socket, net::buffer(bytes), [&](beast::error_code write_ec, size_t) {
          if (!write_ec && half_close) {
            beast::error_code ignored;
            socket.shutdown(tcp::socket::shutdown_send, ignored);
          }
        });
        read_more();
      });
  ioc.run_for(timeout);
  if (completed) *completed = done;
  beast::error_code ignored;
  socket.close(ignored);
  ioc.restart();
  ioc.run_for(std::chrono::seconds(1));
  return received;
}

}  // namespace cartomatic::gcs::testing
