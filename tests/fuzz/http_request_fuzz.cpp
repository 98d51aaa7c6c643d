// The station's HTTP request path without a socket: bytes -> Beast's request
// parser (the limits of http_session.cpp) -> HandleRequest
// (gcs_server/http/request_handler.h) against the in-memory FakeBackend. Every
// parsed request gets a response with a status, never an exception or a 500.
// The bearer token and a session cookie are fixed, so the seeds reach the
// authenticated routes.
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "gcs_server/http/auth.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/testing/fake_backend.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic::gcs;
  namespace beast = boost::beast;
  static cartomatic::gcs::testing::FakeBackend* backend = [] {
    auto* b = new cartomatic::gcs::testing::FakeBackend(3);
    b->AddMission("finished");
    return b;
  }();
  static Authenticator* auth = new Authenticator(kToken);
  static const HandlerOptions options;

  beast::error_code ec;
  size_t used = 0;
  const auto* bytes = reinterpret_cast<const char*>(data);
  // Requests back to back, as on a keep-alive connection.
  for (int k = 0; k < 4 && used < size; ++k) {
    std::optional<http::request_parser<http::string_body>> p;
    p.emplace();
    p->body_limit(options.max_body_bytes);
    p->header_limit(16 * 1024);
    p->eager(true);
    const size_t n = p->put(boost::asio::buffer(bytes + used, size - used), ec);
    if (!ec && !p->is_done()) p->put_eof(ec);
    if (ec || !p->is_done()) break;
    used += n == 0 ? size - used : n;
    HttpRequest request = p->release();
    RequestContext context{*backend, *auth, options, "127.0.0.1:1"};
    const HttpResponse response = HandleRequest(request, context);
    FUZZ_CHECK(response.result_int() >= 100 && response.result_int() < 600);
    FUZZ_CHECK(response.result() != http::status::internal_server_error);
    // A mission the fuzzer started is aborted, so the next input can start one.
    if (auto missions = backend->Missions(); missions.ok()) {
      for (const auto& m : *missions) {
        if (m.state == MissionState::kRunning) (void)backend->AbortMission(m.id, "fuzz");
      }
    }
  }
  return 0;
}
