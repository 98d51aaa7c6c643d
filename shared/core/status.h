// Expected failures as values (style guide §4, after LevelDB's Status and
// Abseil's StatusOr). A broken invariant is a bug and aborts instead (CHECK).
#ifndef CARTOMATIC_SHARED_CORE_STATUS_H_
#define CARTOMATIC_SHARED_CORE_STATUS_H_

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace cartomatic {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // The caller passed something malformed (flags, config, request).
  kNotFound,            // A file, mission or robot that does not exist.
  kDataLoss,            // A file or message that does not parse (names file, line, field).
  kOutOfRange,          // A value outside its allowed range (pose off the map, 10^9 pixels).
  kFailedPrecondition,  // Valid request in the wrong state (goal occupied, mission running).
  kUnavailable,         // A peer or resource is not there right now.
  kDeadlineExceeded,    // A time budget ran out.
  kCancelled,           // Stopped on request.
  kInternal,            // Something that should not happen but is not worth aborting.
};

std::string_view StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK.
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "DATA_LOSS: map.yaml:3: field 'resolution': not a number".
  std::string ToString() const;

  // Prefixes context ("while loading scenario.json: ...") keeping the code.
  Status WithContext(std::string_view context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgumentError(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status NotFoundError(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
inline Status DataLossError(std::string m) { return Status(StatusCode::kDataLoss, std::move(m)); }
inline Status OutOfRangeError(std::string m) {
  return Status(StatusCode::kOutOfRange, std::move(m));
}
inline Status FailedPreconditionError(std::string m) {
  return Status(StatusCode::kFailedPrecondition, std::move(m));
}
inline Status UnavailableError(std::string m) {
  return Status(StatusCode::kUnavailable, std::move(m));
}
inline Status InternalError(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }

// Either a T or a non-OK Status.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}        // NOLINT: implicit by design.
  Result(Status status) : data_(std::move(status)) {  // NOLINT: implicit by design.
    if (std::get<Status>(data_).ok()) {
      std::fprintf(stderr, "Result constructed from an OK status without a value\n");
      std::abort();
    }
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(data_); }

  // REQUIRES: ok().
  const T& value() const& { return std::get<T>(CheckedData()); }
  T& value() & { return std::get<T>(CheckedData()); }
  T&& value() && { return std::get<T>(std::move(CheckedData())); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  const std::variant<T, Status>& CheckedData() const {
    if (!ok()) {
      std::fprintf(stderr, "Result::value() on error: %s\n",
                   std::get<Status>(data_).ToString().c_str());
      std::abort();
    }
    return data_;
  }
  std::variant<T, Status>& CheckedData() {
    std::as_const(*this).CheckedData();
    return data_;
  }
  std::variant<T, Status> data_;
};

}  // namespace cartomatic

// Invariant checks: a failure is a bug, so print where and abort.
#define CARTO_CHECK(cond)                                                           \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

#define CARTO_RETURN_IF_ERROR(expr)    \
  do {                                 \
    ::cartomatic::Status _st = (expr); \
    if (!_st.ok()) return _st;         \
  } while (0)

#endif  // CARTOMATIC_SHARED_CORE_STATUS_H_
