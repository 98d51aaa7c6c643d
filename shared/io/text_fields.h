// Whitespace-separated text fields and exact number parsing for the log and map
// readers. std::from_chars: locale-independent, no allocation, and it rejects
// trailing garbage ("1.5m") that stream extraction would silently accept.
#ifndef CARTOMATIC_SHARED_IO_TEXT_FIELDS_H_
#define CARTOMATIC_SHARED_IO_TEXT_FIELDS_H_

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cartomatic::io {

// Replaces *fields with the space/tab/CR-separated tokens of `line` (views into
// `line`). Reuses the vector's storage so per-line parsing does not allocate.
void SplitFields(std::string_view line, std::vector<std::string_view>* fields);

// Walks a text line by line (LF or CRLF), each split into fields; blank lines
// and '#' comments (to the end of a line) are skipped.
//   FieldLines lines(text);
//   while (lines.Next()) Use(lines.line_number(), lines.fields());
class FieldLines {
 public:
  explicit FieldLines(std::string_view text) : rest_(text) {}
  // Moves to the next line that has fields; false at the end of the text.
  bool Next();
  const std::vector<std::string_view>& fields() const { return fields_; }
  size_t line_number() const { return line_number_; }  // 1-based.

 private:
  std::string_view rest_;
  std::vector<std::string_view> fields_;
  size_t line_number_ = 0;
};

// The whole token as a number, or nullopt (empty, trailing characters,
// overflow). "nan" and "inf" parse; callers that need finite values check.
std::optional<double> ParseDouble(std::string_view token);
std::optional<int64_t> ParseInt(std::string_view token);

// Concatenation for error messages. Prefer it to chains of operator+ that start
// with a literal: GCC 12 reports a false -Wrestrict on "literal" + std::string&&
// (GCC bug 105651), and this allocates once.
std::string StrCat(std::initializer_list<std::string_view> pieces);

// Shortest text that parses back to exactly `value` (for files we write and
// read back: a map's resolution and origin must survive the round trip).
std::string FormatDouble(double value);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_TEXT_FIELDS_H_
