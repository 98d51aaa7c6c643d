#include "gcs_server/http/http_errors.h"

#include <cctype>
#include <cstdio>

namespace cartomatic::gcs {
namespace http_internal {

using json = nlohmann::json;

std::string Excerpt(std::string_view s) {
  constexpr size_t kMax = 64;
  if (s.size() <= kMax) return std::string(s);
  return std::string(s.substr(0, kMax)) + "...";
}

void LogRequest(const RequestContext& context, const HttpRequest& request, std::string_view what) {
  std::fprintf(stderr, "gcs-server: %s %s from %s: %.*s\n",
               std::string(request.method_string()).c_str(),
               Excerpt(std::string_view(request.target().data(), request.target().size())).c_str(),
               context.peer.c_str(), static_cast<int>(what.size()), what.data());
}

HttpResponse JsonResponse(const HttpRequest& request, http::status status, const json& body) {
  HttpResponse response{status, request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  response.body() = DumpJson(body);
  response.prepare_payload();
  return response;
}

HttpResponse Error(const HttpRequest& request, http::status status, std::string_view code,
                   std::string_view message) {
  return MakeErrorResponse(request.version(), request.keep_alive(), status, code, message);
}

HttpResponse Error(const HttpRequest& request, const RequestContext& context,
                   const Status& status) {
  if (HttpErrorFor(status.code()).status == http::status::internal_server_error ||
      PublicMessage(status) != status.message()) {
    LogRequest(context, request, status.ToString());
  }
  return MakeErrorResponse(request.version(), request.keep_alive(), status);
}

HttpResponse MethodNotAllowed(const HttpRequest& request, std::string_view allow) {
  HttpResponse response = Error(
      request, http::status::method_not_allowed, "METHOD_NOT_ALLOWED",
      "method " + std::string(request.method_string()) + " not allowed; use " + std::string(allow));
  response.set(http::field::allow, std::string(allow));
  return response;
}

HttpResponse NotFound(const HttpRequest& request, std::string_view what) {
  return Error(request, http::status::not_found, "NOT_FOUND", what);
}

}  // namespace http_internal

HttpError HttpErrorFor(StatusCode code) {
  switch (code) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kOutOfRange:
      return {http::status::bad_request, "INVALID_ARGUMENT"};
    case StatusCode::kNotFound:
      return {http::status::not_found, "NOT_FOUND"};
    case StatusCode::kFailedPrecondition:
      return {http::status::conflict, "FAILED_PRECONDITION"};
    case StatusCode::kUnavailable:
    case StatusCode::kDeadlineExceeded:
    case StatusCode::kCancelled:
      return {http::status::service_unavailable, "UNAVAILABLE"};
    case StatusCode::kOk:  // An OK status is not an error: a bug of the caller.
    case StatusCode::kDataLoss:
    case StatusCode::kInternal:
      break;
  }
  return {http::status::internal_server_error, "INTERNAL"};
}

HttpResponse MakeErrorResponse(unsigned version, bool keep_alive, http::status status,
                               std::string_view code, std::string_view message) {
  HttpResponse response{status, version};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(keep_alive);
  response.body() = DumpJson({{"error", {{"code", code}, {"message", message}}}});
  response.prepare_payload();
  return response;
}

HttpResponse MakeErrorResponse(unsigned version, bool keep_alive, const Status& status) {
  const HttpError error = HttpErrorFor(status.code());
  return MakeErrorResponse(version, keep_alive, error.status, error.code, PublicMessage(status));
}

namespace {

bool LooksInternal(std::string_view m) {
  // An absolute path: '/' at the start of a word followed by a name ("/var",
  // "/home/x/missions.db"); the routes' own "/api/v1/..." never reach here.
  for (size_t i = 0; i < m.size(); ++i) {
    if (m[i] != '/' || i + 1 >= m.size()) continue;
    const bool word_start = i == 0 || m[i - 1] == ' ' || m[i - 1] == '\'' || m[i - 1] == '"' ||
                            m[i - 1] == '(' || m[i - 1] == '=';
    const unsigned char next = static_cast<unsigned char>(m[i + 1]);
    if (word_start && (std::isalnum(next) || next == '.' || next == '_')) return true;
  }
  for (std::string_view marker :
       {".db", "sqlite", "SQL", "SELECT ", "INSERT ", "UPDATE ", "DELETE ", "CREATE ", "filesystem",
        "errno", "No such file", "Permission denied", "std::", "what():"}) {
    if (m.find(marker) != std::string_view::npos) return true;
  }
  return false;
}

}  // namespace

std::string PublicMessage(const Status& status) {
  switch (status.code()) {
    case StatusCode::kOk:
    case StatusCode::kDataLoss:
    case StatusCode::kInternal:
      return "internal error (logged)";
    default:
      break;
  }
  if (!LooksInternal(status.message())) return status.message();
  switch (status.code()) {
    case StatusCode::kNotFound:
      return "not found (logged)";
    case StatusCode::kFailedPrecondition:
      return "not possible now (logged)";
    case StatusCode::kInvalidArgument:
    case StatusCode::kOutOfRange:
      return "refused by the store (logged)";
    default:
      return "the station's store is unavailable (logged)";
  }
}

std::string DumpJson(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace cartomatic::gcs
