// Small helpers the benchmark programs share: their flags and their figures.
// Header-only, no test framework.
#ifndef CARTOMATIC_SHARED_TESTING_BENCH_STATS_H_
#define CARTOMATIC_SHARED_TESTING_BENCH_STATS_H_

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <string>
#include <vector>

namespace cartomatic::testing {

// "1,10,50" -> {1, 10, 50}; empty when any item is not a positive integer.
inline std::vector<int> ParsePositiveList(const std::string& text) {
  std::vector<int> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    int value = 0;
    const auto [end, ec] = std::from_chars(text.data() + start, text.data() + comma, value);
    if (ec != std::errc() || end != text.data() + comma || value <= 0) return {};
    out.push_back(value);
    start = comma + 1;
  }
  return out;
}

// The nearest-rank p-quantile (p in [0, 1]) of `values`, which it reorders;
// T() when empty.
template <typename T>
T Percentile(std::vector<T>& values, double p) {
  if (values.empty()) return T();
  const size_t index = std::min(
      values.size() - 1, static_cast<size_t>(p * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index),
                   values.end());
  return values[index];
}

}  // namespace cartomatic::testing

#endif  // CARTOMATIC_SHARED_TESTING_BENCH_STATS_H_
