#include "shared/http/http_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

namespace cartomatic::http {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

}  // namespace

Result<HttpClientReply> HttpFetch(const std::string& host, uint16_t port,
                                  const HttpClientRequest& request,
                                  std::chrono::milliseconds timeout) {
  const std::string where = host + ":" + std::to_string(port);
  try {
    net::io_context io;
    tcp::resolver resolver(io);
    beast::tcp_stream stream(io);
    beast::error_code ec;
    const auto endpoints = resolver.resolve(host, std::to_string(port), ec);
    if (ec) return UnavailableError("cannot resolve " + where + ": " + ec.message());

    beast::http::request<beast::http::string_body> req;
    req.method_string(request.method);
    req.target(request.target);
    req.version(11);
    req.set(beast::http::field::host, where);
    req.set(beast::http::field::user_agent, "cartomatic-http-client");
    for (const auto& [name, value] : request.headers) req.set(name, value);
    if (!request.body.empty()) req.set(beast::http::field::content_type, request.content_type);
    req.body() = request.body;
    req.prepare_payload();

    beast::http::response<beast::http::string_body> res;
    beast::flat_buffer buffer;
    bool timed_out = false;
    // One deadline for connect + write + read; the async calls run on this thread.
    stream.expires_after(timeout);
    stream.async_connect(endpoints, [&](beast::error_code e, const tcp::endpoint&) {
      if (e) {
        timed_out = e == beast::error::timeout;
        ec = e;
        return;
      }
      beast::http::async_write(stream, req, [&](beast::error_code e2, size_t) {
        if (e2) {
          timed_out = e2 == beast::error::timeout;
          ec = e2;
          return;
        }
        beast::http::async_read(stream, buffer, res, [&](beast::error_code e3, size_t) {
          timed_out = e3 == beast::error::timeout;
          ec = e3;
        });
      });
    });
    io.run();
    if (timed_out)
      return Status(StatusCode::kDeadlineExceeded, request.method + " " + request.target + " to " +
                                                       where + ": no answer within " +
                                                       std::to_string(timeout.count()) + " ms");
    if (ec)
      return UnavailableError(request.method + " " + request.target + " to " + where + ": " +
                              ec.message());
    beast::error_code ignored;
    stream.socket().shutdown(tcp::socket::shutdown_both, ignored);
    HttpClientReply reply;
    reply.status = static_cast<int>(res.result_int());
    reply.content_type = std::string(res[beast::http::field::content_type]);
    reply.body = std::move(res.body());
    return reply;
  } catch (const std::exception& e) {
    return UnavailableError(request.method + " " + request.target + " to " + where + ": " +
                            e.what());
  }
}

Result<uint16_t> FreeLoopbackPort() {
  net::io_context ioc;
  tcp::acceptor acceptor(ioc);
  beast::error_code ec;
  acceptor.open(tcp::v4(), ec);
  if (!ec) acceptor.bind(tcp::endpoint(net::ip::make_address("127.0.0.1"), 0), ec);
  if (ec) return UnavailableError("cannot bind 127.0.0.1:0: " + ec.message());
  const uint16_t port = acceptor.local_endpoint(ec).port();
  if (ec) return UnavailableError("cannot read the bound port of 127.0.0.1:0: " + ec.message());
  acceptor.close(ec);
  return port;
}

}  // namespace cartomatic::http
