// Names of an enum whose values are 0..N-1, in one table: the presentation
// edge (JSON, logs, stored text) of the core vocabulary's enums.
#ifndef CARTOMATIC_SHARED_CORE_ENUM_NAMES_H_
#define CARTOMATIC_SHARED_CORE_ENUM_NAMES_H_

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace cartomatic {

// names[k] is the name of the value k; "invalid" for a value outside the table.
template <typename E, size_t N>
constexpr std::string_view EnumName(const std::array<std::string_view, N>& names, E value) {
  const auto k = static_cast<size_t>(value);
  return k < N ? names[k] : "invalid";
}

// The value named `name`, or nullopt.
template <typename E, size_t N>
constexpr std::optional<E> EnumFromName(const std::array<std::string_view, N>& names,
                                        std::string_view name) {
  for (size_t k = 0; k < N; ++k) {
    if (names[k] == name) return static_cast<E>(k);
  }
  return std::nullopt;
}

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_ENUM_NAMES_H_
