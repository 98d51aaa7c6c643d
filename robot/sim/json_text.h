// A JSON value as a short text for error messages (issue 18 §3 probes): a
// scalar as its JSON (invalid UTF-8 from a YAML scenario replaced by U+FFFD,
// cut at 64 characters), an array or object only as its kind and size.
// json::dump() of a value nested 100k deep recurses once per level and
// overflows the stack, and dump() of a string that is not UTF-8 throws
// type_error 316: neither may happen on the way to reporting bad input.
#ifndef CARTOMATIC_ROBOT_SIM_JSON_TEXT_H_
#define CARTOMATIC_ROBOT_SIM_JSON_TEXT_H_

#include <nlohmann/json.hpp>
#include <string>

namespace cartomatic::sim {

inline std::string JsonValueText(const nlohmann::json& v) {
  if (v.is_array()) return "an array of " + std::to_string(v.size());
  if (v.is_object()) return "an object of " + std::to_string(v.size()) + " keys";
  std::string text = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  constexpr size_t kMaxChars = 64;
  if (text.size() > kMaxChars) {
    size_t cut = kMaxChars;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
    text = text.substr(0, cut) + "...";
  }
  return text;
}

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_JSON_TEXT_H_
