// What the multi-process mission tests share (tests/mission_test.cpp,
// mission_station_test.cpp, mission_products_test.cpp): running `cartomatic
// mission` with the built executables next to the test, its output folder and
// scenario, and the checks every mission case makes (issue 5 §5). Each case
// runs on its own DDS domain (CARTOMATIC_TEST_DOMAIN, set per CTest case,
// 60..101; the DDS unit tests use 110..121).
#pragma once

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "shared/process/process_group.h"

namespace cartomatic::mission_test {

// The folder of the running test executable (where the build puts every binary).
std::string BinDir();

// CARTOMATIC_TEST_DOMAIN, or `fallback` when it is not set.
int Domain(int fallback);

// A fresh output folder under the test's working directory.
std::string OutDir(const std::string& name);

// The test scenario: a generated building of 6 rooms along an 18 m corridor,
// 3 robots, lockstep, a budget of simulated time. Returns the scenario's path.
std::string WriteScenario(const std::string& dir, double time_limit_s);

// Stdout of a shell command (the archive is checked with Info-ZIP's unzip).
std::string Shell(const std::string& command);

// The contents of a file; a test failure (and "") when it cannot be read.
std::string FileBytes(const std::string& path);

struct MissionRun {
  std::optional<process::ChildExit> exit;
  std::string log;
  nlohmann::json summary;
};

// Runs `cartomatic mission ARGS --out out --domain D`, waiting up to
// timeout (wall). `during` (optional) is called with the group while it runs.
MissionRun RunMission(
    std::vector<std::string> args, const std::string& out, int domain,
    std::chrono::seconds timeout = std::chrono::seconds(540),
    const std::function<void(process::ProcessGroup&, const std::string&)>& during = {});

// No process of the mission outlives it.
void ExpectNoOrphans(const nlohmann::json& summary);

// The runner's outputs for `robots` robots are all in `out`.
void ExpectOutputs(const std::string& out, int robots);

// Known cells (m²) of the station's final map in its bundle: the map.pgm
// pixels that are not 205 (unknown), at map.yaml's resolution.
double BundleMapArea(const std::string& bundle);

// Every keyframe each robot recorded is in the station's store and final map
// (3 robots; see the definition for what is compared).
void ExpectEveryKeyframeStored(const MissionRun& run, const std::string& out);

// The summary without what depends on the wall clock or the process: wall
// times, CPU, memory, pids, the DDS domain and the output folder's paths
// (issue 17 §3, reproducible lockstep missions).
nlohmann::json WithoutWallClock(const nlohmann::json& j, const std::string& out);

}  // namespace cartomatic::mission_test
