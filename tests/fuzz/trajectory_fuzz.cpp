// Trajectory files (shared/io/trajectory_file.h): any text parses or fails
// with a message; what parses formats and parses back to as many poses.
#include "shared/io/trajectory_file.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const Result<std::vector<io::TrajectoryPose>> poses =
      io::ParseTrajectory(fuzz::AsText(data, size), "fuzz.txt");
  if (!poses.ok()) return 0;
  const Result<std::string> text = io::FormatTrajectory(*poses);
  if (!text.ok()) return 0;  // A pose the writer refuses is reported, not written.
  const Result<std::vector<io::TrajectoryPose>> again = io::ParseTrajectory(*text, "again.txt");
  FUZZ_CHECK(again.ok());
  FUZZ_CHECK(again->size() == poses->size());
  return 0;
}
