#include "gcs_server/http/auth.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <system_error>

namespace cartomatic::gcs {
namespace {

namespace fs = std::filesystem;

bool IsHexToken(std::string_view s) {
  if (s.size() != 32) return false;
  for (char c : s) {
    if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::string ErrnoText() { return std::strerror(errno); }

Status WriteAll(int fd, std::string_view data, const fs::path& path) {
  while (!data.empty()) {
    ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return UnavailableError("cannot write " + path.string() + ": " + ErrnoText());
    }
    data.remove_prefix(static_cast<size_t>(n));
  }
  return Status::Ok();
}

Result<OperatorToken> ReadToken(const fs::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return UnavailableError("cannot open " + path.string() + ": " + ErrnoText());
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return UnavailableError("cannot stat " + path.string() + ": " + ErrnoText());
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return FailedPreconditionError(path.string() + ": not a regular file");
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return FailedPreconditionError(path.string() + ": mode " + mode +
                                   " lets group or others access the operator token; run "
                                   "'chmod 600 " +
                                   path.string() + "' (or delete it to get a new token)");
  }
  std::string text;
  char buffer[256];
  for (;;) {
    ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    text.append(buffer, static_cast<size_t>(n));
    if (text.size() > 4096) break;  // A token file is 33 bytes; do not slurp a wrong file.
  }
  ::close(fd);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (!IsHexToken(text)) {
    return DataLossError(path.string() + ": expected 32 hex digits (delete it to get a new token)");
  }
  return OperatorToken{text, false};
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string RandomHex128() {
  std::random_device device;
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(32);
  for (int word = 0; word < 4; ++word) {
    uint32_t bits = device();
    for (int nibble = 0; nibble < 8; ++nibble) {
      out.push_back(kDigits[bits & 0xF]);
      bits >>= 4;
    }
  }
  return out;
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // The length is not secret (every token is 32 digits); the contents are.
  const size_t n = a.size() > b.size() ? a.size() : b.size();
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

Result<OperatorToken> LoadOrCreateToken(const fs::path& data_dir) {
  std::error_code ec;
  fs::create_directories(data_dir, ec);
  if (ec) return UnavailableError("cannot create " + data_dir.string() + ": " + ec.message());
  const fs::path path = data_dir / "token";
  if (fs::exists(fs::symlink_status(path, ec))) return ReadToken(path);

  const std::string token = RandomHex128();
  // A random name: concurrent starts (even threads of one process) never share it.
  const fs::path temp = data_dir / ("token.tmp." + RandomHex128());
  int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) return UnavailableError("cannot create " + temp.string() + ": " + ErrnoText());
  Status written = WriteAll(fd, token + "\n", temp);
  if (written.ok() && ::fsync(fd) != 0) {
    written = UnavailableError("cannot fsync " + temp.string() + ": " + ErrnoText());
  }
  ::close(fd);
  if (!written.ok()) {
    ::unlink(temp.c_str());
    return written;
  }
  // link() fails with EEXIST instead of replacing: whoever links first wins.
  const int linked = ::link(temp.c_str(), path.c_str());
  const int link_errno = errno;
  ::unlink(temp.c_str());
  if (linked != 0) {
    if (link_errno == EEXIST) return ReadToken(path);
    return UnavailableError("cannot create " + path.string() + ": " + std::strerror(link_errno));
  }
  return OperatorToken{token, true};
}

Authenticator::Authenticator(std::string token, AuthOptions options)
    : token_(std::move(token)), options_(options), throttle_(options.throttle) {
  CARTO_CHECK(!token_.empty());
  CARTO_CHECK(options_.max_sessions > 0);
}

bool Authenticator::CheckToken(std::string_view candidate) const {
  return ConstantTimeEquals(candidate, token_);
}

std::optional<std::string> Authenticator::Login(std::string_view token) {
  if (!CheckToken(token)) return std::nullopt;
  std::string id = RandomHex128();
  std::lock_guard<std::mutex> lock(mu_);
  const uint64_t number = next_number_++;
  sessions_[id] = number;
  by_age_[number] = id;
  while (sessions_.size() > options_.max_sessions) {
    auto oldest = by_age_.begin();
    sessions_.erase(oldest->second);
    by_age_.erase(oldest);
  }
  return id;
}

void Authenticator::Logout(std::string_view session_id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(std::string(session_id));
  if (it == sessions_.end()) return;
  by_age_.erase(it->second);
  sessions_.erase(it);
}

std::optional<std::string> Authenticator::SessionWho(std::string_view session_id) const {
  // Session ids are 128 random bits: a hash lookup's timing cannot be used to
  // guess one, unlike a prefix comparison against a single secret.
  if (session_id.empty()) return std::nullopt;
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(std::string(session_id));
  if (it == sessions_.end()) return std::nullopt;
  return "session " + std::to_string(it->second);
}

std::optional<std::string> Authenticator::Authenticate(
    std::string_view cookie_header, std::string_view authorization_header) const {
  if (auto id = FindCookie(cookie_header, kSessionCookieName)) {
    if (auto who = SessionWho(*id)) return who;
  }
  std::string_view auth = Trim(authorization_header);
  constexpr std::string_view kBearer = "bearer ";
  if (auth.size() > kBearer.size() && EqualsIgnoreCase(auth.substr(0, kBearer.size()), kBearer)) {
    if (CheckToken(Trim(auth.substr(kBearer.size())))) return std::string("bearer");
  }
  return std::nullopt;
}

size_t Authenticator::session_count() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sessions_.size();
}

std::optional<std::string_view> FindCookie(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const size_t semi = header.find(';');
    std::string_view pair = Trim(header.substr(0, semi));
    header = semi == std::string_view::npos ? std::string_view() : header.substr(semi + 1);
    const size_t eq = pair.find('=');
    if (eq == std::string_view::npos) continue;
    if (Trim(pair.substr(0, eq)) != name) continue;
    std::string_view value = Trim(pair.substr(eq + 1));
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
      value = value.substr(1, value.size() - 2);
    }
    return value;
  }
  return std::nullopt;
}

std::string SessionCookie(std::string_view session_id) {
  return std::string(kSessionCookieName) + "=" + std::string(session_id) +
         "; HttpOnly; SameSite=Strict; Path=/";
}

std::string ExpiredSessionCookie() {
  return std::string(kSessionCookieName) + "=; HttpOnly; SameSite=Strict; Path=/; Max-Age=0";
}

}  // namespace cartomatic::gcs
