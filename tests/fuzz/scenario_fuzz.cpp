// Scenario files (robot/sim_dds/scenario_loading.h ParseScenarioText and
// robot/sim/scenario.h ParseScenario), JSON or YAML by the first byte: any
// text gives a valid scenario or an error naming the key; a valid scenario
// written back (ScenarioToJson) parses again.
#include "robot/sim/scenario.h"
#include "robot/sim_dds/scenario_loading.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const fuzz::Selected in = fuzz::Select(data, size);
  const char* name = in.selector % 2 == 0 ? "fuzz.json" : "fuzz.yaml";
  const Result<nlohmann::json> json = sim_dds::ParseScenarioText(in.rest, name);
  if (!json.ok()) return 0;
  const Result<sim::Scenario> scenario = sim::ParseScenario(*json);
  if (!scenario.ok()) {
    FUZZ_CHECK(!scenario.status().message().empty());
    return 0;
  }
  const Result<sim::Scenario> again = sim::ParseScenario(sim::ScenarioToJson(*scenario));
  FUZZ_CHECK(again.ok());
  return 0;
}
