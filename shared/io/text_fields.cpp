#include "shared/io/text_fields.h"

#include <array>
#include <charconv>
#include <system_error>

#include "shared/core/status.h"

namespace cartomatic::io {
namespace {

bool IsSeparator(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// from_chars does not accept a leading '+', which some writers emit.
std::string_view StripPlus(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  return token;
}

}  // namespace

void SplitFields(std::string_view line, std::vector<std::string_view>* fields) {
  fields->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSeparator(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsSeparator(line[i])) ++i;
    if (i > start) fields->push_back(line.substr(start, i - start));
  }
}

bool FieldLines::Next() {
  while (!rest_.empty()) {
    const size_t eol = rest_.find('\n');
    std::string_view line = rest_.substr(0, eol);
    rest_.remove_prefix(eol == std::string_view::npos ? rest_.size() : eol + 1);
    ++line_number_;
    SplitFields(line.substr(0, line.find('#')), &fields_);
    if (!fields_.empty()) return true;
  }
  fields_.clear();
  return false;
}

std::optional<double> ParseDouble(std::string_view token) {
  token = StripPlus(token);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (token.empty() || ec != std::errc() || end != token.data() + token.size()) {
    return std::nullopt;
  }
  return value;
}

std::optional<int64_t> ParseInt(std::string_view token) {
  token = StripPlus(token);
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (token.empty() || ec != std::errc() || end != token.data() + token.size()) {
    return std::nullopt;
  }
  return value;
}

std::string StrCat(std::initializer_list<std::string_view> pieces) {
  size_t size = 0;
  for (std::string_view piece : pieces) size += piece.size();
  std::string out;
  out.reserve(size);
  for (std::string_view piece : pieces) out.append(piece);
  return out;
}

std::string FormatDouble(double value) {
  std::array<char, 32> buffer;
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  // 32 characters hold any double in shortest form, so this cannot fail.
  CARTO_CHECK(ec == std::errc());
  return std::string(buffer.data(), end);
}

}  // namespace cartomatic::io
