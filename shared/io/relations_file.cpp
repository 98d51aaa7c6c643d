#include "shared/io/relations_file.h"

#include <array>
#include <cmath>
#include <optional>

#include "shared/io/file_util.h"
#include "shared/io/text_fields.h"

namespace cartomatic::io {
namespace {

constexpr std::array<std::string_view, 8> kFieldNames = {"t1", "t2",   "x",     "y",
                                                         "z",  "roll", "pitch", "yaw"};
constexpr size_t kRoll = 5;
constexpr size_t kPitch = 6;

}  // namespace

Result<std::vector<RelationRecord>> ParseRelations(std::string_view text,
                                                   std::string_view source_name) {
  std::vector<RelationRecord> relations;
  FieldLines lines(text);
  while (lines.Next()) {
    const std::vector<std::string_view>& fields = lines.fields();
    const size_t line_number = lines.line_number();
    const std::string where = StrCat({source_name, ":", std::to_string(line_number), ": "});
    if (fields.size() != kFieldNames.size()) {
      return DataLossError(StrCat({where, "expected 8 fields (t1 t2 x y z roll pitch yaw), got ",
                                   std::to_string(fields.size())}));
    }
    std::array<double, 8> v{};
    for (size_t f = 0; f < fields.size(); ++f) {
      const std::optional<double> value = ParseDouble(fields[f]);
      if (!value || !std::isfinite(*value)) {
        return DataLossError(
            StrCat({where, "field '", kFieldNames[f], "': ", value ? "not finite" : "not a number",
                    ": '", fields[f], "'"}));
      }
      v[f] = *value;
    }
    for (size_t f : {kRoll, kPitch}) {
      if (std::abs(v[f]) > kPlanarTolerance) {
        return OutOfRangeError(StrCat({where, "field '", kFieldNames[f], "': ", fields[f],
                                       " is not 0; only planar relations can be evaluated"}));
      }
    }
    relations.push_back(
        {.t1 = v[0], .t2 = v[1], .delta = Pose2(v[2], v[3], v[7]), .line = line_number});
  }
  return relations;
}

Result<std::vector<RelationRecord>> ReadRelations(const std::string& path) {
  Result<std::string> text = ReadFileToString(path, kMaxDataFileBytes);
  if (!text.ok()) return text.status();
  return ParseRelations(*text, path);
}

}  // namespace cartomatic::io
