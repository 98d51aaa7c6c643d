// A small blocking HTTP/1.1 client over Boost.Beast, for the programs that
// drive the ground station without a browser (`cartomatic mission --gcs`,
// benchmarks, tests): one request per connection, a deadline on the whole
// exchange. It lives below both the robots' programs and the station, and
// knows nothing of the station's API; Beast stays in the .cpp.
//
// Thread-safety: HttpFetch may run on several threads at once (each call has
// its own io_context); it blocks the calling thread for at most `timeout`
// (name resolution aside).
#ifndef CARTOMATIC_SHARED_HTTP_HTTP_CLIENT_H_
#define CARTOMATIC_SHARED_HTTP_HTTP_CLIENT_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::http {

struct HttpClientRequest {
  std::string method = "GET";
  std::string target = "/";  // Path and query.
  std::string body;
  std::string content_type = "application/json";  // Sent when body is not empty.
  std::vector<std::pair<std::string, std::string>> headers;
};

struct HttpClientReply {
  int status = 0;
  std::string content_type;
  std::string body;
};

// Errors: kUnavailable (connect or I/O failed, names host:port), kDeadlineExceeded.
// An HTTP error status is a reply, not an error.
Result<HttpClientReply> HttpFetch(const std::string& host, uint16_t port,
                                  const HttpClientRequest& request,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(10));

// A TCP port that was free on 127.0.0.1 a moment ago: bound to port 0 (the
// kernel's choice), read and closed. Another process may take it before the
// caller binds it; a server started on it then fails to bind, loudly.
// Errors: kUnavailable (no socket could be bound), with the system's reason.
Result<uint16_t> FreeLoopbackPort();

}  // namespace cartomatic::http

#endif  // CARTOMATIC_SHARED_HTTP_HTTP_CLIENT_H_
