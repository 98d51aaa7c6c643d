// The guards on what a DDS sample carries in and out beyond its fields'
// ranges (harden5, issue 18 §3): a sample's stamp within +-1e10 s, and its
// strings well-formed UTF-8 both ways. Internal to cartomatic_dds: the
// conversions (conversions.cpp and the others) share them so they refuse
// alike. The range checks on fields are in sample_checks.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace cartomatic::dds {

// A sample's stamp (issue 18 §3 "stamps in DDS samples"): |t| <= 1e10 s, the
// logs' limit (docs/operations.md "Input limits"); beyond, a reader's Time
// arithmetic (a stamp plus a period) could overflow int64 microseconds.
// kOutOfRange "<topic>: stamp 1e+13 s is beyond +-1e10 s".
inline constexpr int64_t kMaxStampMicros = 10'000'000'000'000'000;  // 1e10 s.
Status CheckStamp(std::string_view topic, int64_t stamp_us);

// Copies src into the fixed char array dst[capacity] (capacity >= 1), cut at
// capacity - 1 bytes but never inside a UTF-8 sequence (a detail cut
// mid-character was not UTF-8 on the other side), always NUL-terminated.
void CopyString(char* dst, size_t capacity, std::string_view src);

// The length of the well-formed UTF-8 sequence at s[0] (RFC 3629: no
// overlongs, no surrogates, at most U+10FFFF), 0 if there is none or s is
// empty.
size_t Utf8SequenceLength(std::string_view s);

// s with every byte that is not part of well-formed UTF-8 replaced by U+FFFD:
// the station, the runner's summary.json and the dashboard serialise received
// texts as JSON, and nlohmann's dump() throws on invalid UTF-8.
std::string ToValidUtf8(std::string_view s);

// A received fixed char array (NUL-terminated, or full) as valid UTF-8.
template <size_t N>
std::string ReadString(const char (&src)[N]) {
  return ToValidUtf8(std::string_view(src, strnlen(src, N)));
}

}  // namespace cartomatic::dds
