// The REST half of docs/api.md as one function of (request, context) ->
// response, so tests drive every route without a socket (style §13). The
// server (server.h) only parses, calls HandleRequest and writes the result.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_REQUEST_HANDLER_H_
#define CARTOMATIC_GCS_SERVER_HTTP_REQUEST_HANDLER_H_

#include <boost/beast/http.hpp>
#include <cstddef>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gcs_server/http/auth.h"
#include "gcs_server/http/backend.h"
#include "shared/core/status.h"

namespace cartomatic::gcs {

namespace http = boost::beast::http;

using HttpRequest = http::request<http::string_body>;
using HttpResponse = http::response<http::string_body>;

inline constexpr std::string_view kLivePath = "/api/v1/live";

struct HandlerOptions {
  std::filesystem::path web_root;           // The dashboard (web/dist); empty = no static files.
  size_t max_body_bytes = 64 * 1024;        // Larger request bodies get 413.
  size_t max_static_file_bytes = 64 << 20;  // Refuse to load bigger files into memory (404).
  std::string version = "0.1.0";            // Reported by /api/v1/health.
  // Origins accepted on mutating requests besides OriginAllowed's rule (as
  // ServerOptions::extra_allowed_origins for the WebSocket).
  std::vector<std::string> extra_allowed_origins;
};

// Everything a request may touch. All references are borrowed and outlive the
// call. Thread-safety: HandleRequest may run concurrently on several threads
// with the same Backend and Authenticator (both are safe for concurrent use).
struct RequestContext {
  Backend& backend;
  Authenticator& auth;
  const HandlerOptions& options;
  std::string peer;  // "127.0.0.1:53412", for log lines.
};

// Routes one parsed request. Never throws: a bug surfaces as a logged 500.
// The response has its version, keep-alive and Content-Length set.
HttpResponse HandleRequest(const HttpRequest& request, RequestContext& context);

// The one place a StatusCode becomes an HTTP status and an error code string
// of docs/api.md ("Errors").
struct HttpError {
  http::status status;
  std::string_view code;  // "INVALID_ARGUMENT", "NOT_FOUND", ...
};
HttpError HttpErrorFor(StatusCode code);

// {"error": {"code": ..., "message": ...}} with Cache-Control: no-store.
HttpResponse MakeErrorResponse(unsigned version, bool keep_alive, http::status status,
                               std::string_view code, std::string_view message);
// The message is PublicMessage(status).
HttpResponse MakeErrorResponse(unsigned version, bool keep_alive, const Status& status);

// What a client may read of a Status from the station or its store (issue
// 18): a server fault (INTERNAL, DATA_LOSS) is "internal error (logged)";
// any other message that looks like it holds a server path, SQL or a system
// error text is replaced by a generic one for its code. The caller logs the
// original when the two differ.
std::string PublicMessage(const Status& status);

// Who made the request ("session N" / "bearer"), from its Cookie and
// Authorization headers; nullopt when unauthenticated.
std::optional<std::string> Authenticate(const HttpRequest& request, const Authenticator& auth);

// Decodes %XX escapes (and '+' as space when `plus_is_space`); nullopt on a
// malformed escape.
std::optional<std::string> PercentDecode(std::string_view in, bool plus_is_space);

// "a=1&b=x%20y" -> {a: "1", b: "x y"}; nullopt on a malformed escape. A key
// given twice keeps the last value.
std::optional<std::map<std::string, std::string>> ParseQuery(std::string_view query);

// MIME type by file extension (".js" -> "text/javascript; charset=utf-8").
std::string_view MimeType(std::string_view path);

// Serialises JSON for the wire; invalid UTF-8 (from a client) is replaced, not thrown.
std::string DumpJson(const nlohmann::json& value);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_REQUEST_HANDLER_H_
