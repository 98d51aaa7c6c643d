#include "robot/sim_dds/scenario_loading.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstdlib>
#include <filesystem>

#include "robot/sim/building_generator.h"
#include "robot/sim/world.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"

namespace cartomatic::sim_dds {
namespace {

using nlohmann::json;

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// A plain YAML scalar as the JSON value it denotes (YAML 1.2 core schema);
// quoted scalars stay strings.
json ScalarToJson(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return s;  // Quoted.
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  int64_t i = 0;
  const char* end = s.data() + s.size();
  if (auto [p, ec] = std::from_chars(s.data(), end, i); ec == std::errc() && p == end) return i;
  uint64_t u = 0;
  if (auto [p, ec] = std::from_chars(s.data(), end, u); ec == std::errc() && p == end) return u;
  char* stop = nullptr;
  const double d = std::strtod(s.c_str(), &stop);
  if (stop == s.c_str() + s.size() && std::isfinite(d)) return d;
  return s;
}

Result<json> YamlToJson(const YAML::Node& node, std::string_view source) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return json(nullptr);
    case YAML::NodeType::Scalar:
      return ScalarToJson(node);
    case YAML::NodeType::Sequence: {
      json out = json::array();
      for (const YAML::Node& item : node) {
        Result<json> v = YamlToJson(item, source);
        if (!v.ok()) return v;
        out.push_back(std::move(v).value());
      }
      return out;
    }
    case YAML::NodeType::Map: {
      json out = json::object();
      for (const auto& kv : node) {
        if (!kv.first.IsScalar()) {
          return DataLossError(std::string(source) + ":" +
                               std::to_string(kv.first.Mark().line + 1) + ": keys must be scalars");
        }
        Result<json> v = YamlToJson(kv.second, source);
        if (!v.ok()) return v;
        out[kv.first.Scalar()] = std::move(v).value();
      }
      return out;
    }
  }
  return json(nullptr);
}

}  // namespace

Result<json> ParseScenarioText(std::string_view text, std::string_view source_name) {
  const std::string source(source_name);
  if (EndsWith(source, ".json")) {
    try {
      return json::parse(text);
    } catch (const json::exception& e) {
      // Not only parse_error: a number beyond a double ("22E2222222") throws
      // out_of_range (found by the scenario fuzz target, fuzz7's long run).
      return DataLossError(source + ": " + e.what());
    }
  }
  if (EndsWith(source, ".yaml") || EndsWith(source, ".yml")) {
    try {
      return YamlToJson(YAML::Load(std::string(text)), source);
    } catch (const YAML::Exception& e) {
      return DataLossError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                           std::to_string(e.mark.column + 1) + ": " + e.msg);
    }
  }
  return InvalidArgumentError(source + ": a scenario file ends in .json, .yaml or .yml");
}

Result<sim::Scenario> LoadScenarioFile(const std::string& path) {
  Result<std::string> text = io::ReadFileToString(path);
  if (!text.ok()) return text.status().WithContext("scenario " + path);
  Result<json> j = ParseScenarioText(*text, path);
  if (!j.ok()) return j.status();
  Result<sim::Scenario> scenario = sim::ParseScenario(*j);
  if (!scenario.ok()) return scenario.status().WithContext(path);
  if (!scenario->map_path.empty() && std::filesystem::path(scenario->map_path).is_relative()) {
    scenario->map_path = (std::filesystem::path(path).parent_path() / scenario->map_path)
                             .lexically_normal()
                             .string();
  }
  return scenario;
}

Status WriteScenarioFile(const std::string& path, const sim::Scenario& scenario) {
  return io::WriteFileAtomically(path, sim::ScenarioToJson(scenario).dump(2) + "\n");
}

Result<LoadedScenario> LoadScenarioWorld(const sim::Scenario& scenario) {
  LoadedScenario out;
  out.scenario = scenario;
  std::optional<sim::Building> building;
  if (scenario.map_path.empty()) {
    building = sim::GenerateBuilding(scenario.generated);
    out.occupancy = building->occupancy;
    out.building_start = building->start;
    const sim::BuildingOptions& b = scenario.generated;
    out.source = "generated building, " + std::to_string(b.rooms * b.wings) + " rooms" +
                 (b.wings > 1 ? " in " + std::to_string(b.wings) + " wings" : std::string()) +
                 ", seed " + std::to_string(b.seed);
  } else {
    Result<io::LoadedMap> map = io::LoadRosMap(scenario.map_path);
    if (!map.ok()) return map.status().WithContext("scenario map");
    out.occupancy = std::move(map->occupancy);
    out.source = scenario.map_path;
  }
  // ResolveStarts needs a World; the caller builds its own from the grid, so
  // this one is only for placing the robots.
  const sim::World world(out.occupancy);
  sim::ResolveStartsOptions options;
  options.default_near = out.building_start;
  Result<std::vector<Pose2>> starts = sim::ResolveStarts(world, scenario, options);
  if (!starts.ok()) return starts.status().WithContext("scenario " + out.source);
  out.starts = std::move(starts).value();
  Result<sim::World3D> world3d = sim::BuildWorld3D(
      world, scenario.world3d, building ? &*building : nullptr, scenario.generated.seed);
  if (!world3d.ok()) return world3d.status().WithContext("scenario " + out.source);
  out.world3d = std::make_shared<const sim::World3D>(std::move(world3d).value());
  return out;
}

Result<sim::Scenario> ScenarioWithOverrides(const ScenarioOverrides& o) {
  sim::Scenario scenario;
  if (!o.scenario_file.empty()) {
    Result<sim::Scenario> loaded = LoadScenarioFile(o.scenario_file);
    if (!loaded.ok()) return loaded.status();
    scenario = std::move(loaded).value();
  }
  nlohmann::json j = sim::ScenarioToJson(scenario);
  if (!o.map.empty()) {
    j.erase("building");
    j["map"] = o.map;
  }
  if (o.generate_building) {
    j.erase("map");
    nlohmann::json building = j.value("building", nlohmann::json::object());
    building["rooms"] = *o.generate_building;
    j["building"] = building;
  }
  if (o.robots) {
    j["robots"] = *o.robots;
    if (o.drop_mismatched_starts && j.contains("starts") &&
        j["starts"].size() != static_cast<size_t>(*o.robots)) {
      j.erase("starts");  // The file's starts were for another fleet size.
    }
  }
  if (o.strategy) j["strategy"] = *o.strategy;
  if (o.speed) j["speed"] = *o.speed;
  if (o.seed) {
    j["seed"] = *o.seed;
    // --seed is the generated building's seed too (ScenarioToJson wrote the
    // default building seed explicitly, which would otherwise win).
    if (j.contains("building")) j["building"]["seed"] = *o.seed;
  }
  if (o.time_limit_s) j["time_limit_s"] = *o.time_limit_s;
  Result<sim::Scenario> out = sim::ParseScenario(j);
  if (!out.ok()) return out.status().WithContext("scenario with the command-line overrides");
  return out;
}

}  // namespace cartomatic::sim_dds
