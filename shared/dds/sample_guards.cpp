#include "shared/dds/sample_guards.h"

#include <algorithm>

#include "shared/dds/sample_checks.h"

namespace cartomatic::dds {

Status CheckStamp(std::string_view topic, int64_t stamp_us) {
  if (stamp_us >= -kMaxStampMicros && stamp_us <= kMaxStampMicros) return Status::Ok();
  return OutOfRangeError(std::string(topic) + ": stamp " +
                         FormatNumber(static_cast<double>(stamp_us) * 1e-6) +
                         " s is beyond +-1e10 s");
}

void CopyString(char* dst, size_t capacity, std::string_view src) {
  size_t n = std::min(src.size(), capacity - 1);
  if (n < src.size()) {
    while (n > 0 && (static_cast<unsigned char>(src[n]) & 0xC0) == 0x80) --n;
  }
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

size_t Utf8SequenceLength(std::string_view s) {
  if (s.empty()) return 0;
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(0);
  if (c < 0x80) return 1;
  size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // The second byte's range.
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (s.size() < n || b(1) < lo || b(1) > hi) return 0;
  for (size_t k = 2; k < n; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
  }
  return n;
}

std::string ToValidUtf8(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (size_t k = 0; k < s.size();) {
    const size_t n = Utf8SequenceLength(s.substr(k));
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++k;
    } else {
      out.append(s.substr(k, n));
      k += n;
    }
  }
  return out;
}

}  // namespace cartomatic::dds
