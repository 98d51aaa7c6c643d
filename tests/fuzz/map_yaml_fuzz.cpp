// ROS map_server YAML (shared/io/ros_map.h ParseRosMapYaml): any text gives
// metadata within the documented bounds or an error naming the field.
#include <cmath>

#include "shared/io/ros_map.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const Result<io::RosMapMetadata> meta =
      io::ParseRosMapYaml(fuzz::AsText(data, size), "fuzz.yaml");
  if (!meta.ok()) {
    FUZZ_CHECK(!meta.status().message().empty());
    return 0;
  }
  FUZZ_CHECK(meta->resolution >= io::kMinMapResolution &&
             meta->resolution <= io::kMaxMapResolution);
  FUZZ_CHECK(std::abs(meta->origin.x()) <= io::kMaxAbsMapOrigin &&
             std::abs(meta->origin.y()) <= io::kMaxAbsMapOrigin);
  return 0;
}
