// Reference relations (shared/io/relations_file.h ParseRelations): any text
// gives relations with finite values or an error naming the line.
#include <cmath>

#include "shared/io/relations_file.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const Result<std::vector<io::RelationRecord>> relations =
      io::ParseRelations(fuzz::AsText(data, size), "fuzz.relations");
  if (!relations.ok()) return 0;
  for (const io::RelationRecord& r : *relations) {
    FUZZ_CHECK(std::isfinite(r.delta.x()) && std::isfinite(r.delta.y()) &&
               std::isfinite(r.delta.theta()));
  }
  return 0;
}
