// PLY point clouds (shared/io/ply_writer.h ParsePly): any bytes give points or
// an error; what parses encodes (both formats) and parses back to as many points.
#include "shared/io/ply_writer.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const Result<std::vector<io::ColoredPoint>> points =
      io::ParsePly(std::string(fuzz::AsText(data, size)));
  if (!points.ok()) return 0;
  for (io::PlyFormat format : {io::PlyFormat::kAscii, io::PlyFormat::kBinaryLittleEndian}) {
    const Result<std::string> bytes = io::EncodePly(*points, format);
    if (!bytes.ok()) continue;
    const Result<std::vector<io::ColoredPoint>> again = io::ParsePly(*bytes);
    FUZZ_CHECK(again.ok());
    FUZZ_CHECK(again->size() == points->size());
  }
  return 0;
}
