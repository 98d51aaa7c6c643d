// What the fuzz targets share: the input as text, and FUZZ_CHECK, an oracle
// that aborts (a finding under libFuzzer, a failed CTest under the replay
// driver) with the failed condition, in every build type.
#ifndef CARTOMATIC_TESTS_FUZZ_FUZZ_CHECK_H_
#define CARTOMATIC_TESTS_FUZZ_FUZZ_CHECK_H_

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#define FUZZ_CHECK(condition)                                                                 \
  do {                                                                                        \
    if (!(condition)) {                                                                       \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK(%s) failed\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                           \
    }                                                                                         \
  } while (false)

namespace cartomatic::fuzz {

inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Splits off the first byte as a selector (which variant of the parser to
// drive); the rest is the input.
struct Selected {
  uint8_t selector = 0;
  std::string_view rest;
};
inline Selected Select(const uint8_t* data, size_t size) {
  if (size == 0) return {};
  return {data[0], AsText(data + 1, size - 1)};
}

}  // namespace cartomatic::fuzz

#endif  // CARTOMATIC_TESTS_FUZZ_FUZZ_CHECK_H_
