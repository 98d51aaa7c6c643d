// CARMEN logs (shared/io/carmen_log.h ParseCarmenLog): any bytes give a log or
// an error, never a crash, an overflow or a scan the header promises against.
#include <sstream>

#include "shared/io/carmen_log.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  io::CarmenOptions options;
  options.max_beams = 2048;
  options.max_line_bytes = 64 * 1024;
  std::istringstream in{std::string(fuzz::AsText(data, size))};
  const Result<io::CarmenLog> log = io::ParseCarmenLog(in, "fuzz.clf", options);
  if (!log.ok()) {
    FUZZ_CHECK(!log.status().message().empty());
    return 0;
  }
  for (const io::LogScan& scan : log->scans) {
    FUZZ_CHECK(scan.laser.ranges.size() <= static_cast<size_t>(options.max_beams));
  }
  return 0;
}
