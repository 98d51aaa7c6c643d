// Paris Mines logs (shared/io/mines_log.h ParseMinesLog): any bytes give a log
// or an error naming the line, never a crash or a signed overflow (issue 18).
#include <sstream>

#include "shared/io/mines_log.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  io::MinesLogOptions options;
  options.max_line_bytes = 64 * 1024;
  std::istringstream in{std::string(fuzz::AsText(data, size))};
  const Result<io::MinesLog> log = io::ParseMinesLog(in, "fuzz.dat", options);
  if (!log.ok()) FUZZ_CHECK(!log.status().message().empty());
  return 0;
}
