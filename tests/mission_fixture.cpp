// tests/mission_fixture.h: running `cartomatic mission` and the checks the
// mission cases share.
#include "tests/mission_fixture.h"

#include <gmock/gmock.h>
#include <signal.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "shared/io/file_util.h"

namespace cartomatic::mission_test {

namespace fs = std::filesystem;
using nlohmann::json;

std::string BinDir() { return fs::read_symlink("/proc/self/exe").parent_path().string(); }

int Domain(int fallback) {
  const char* env = std::getenv("CARTOMATIC_TEST_DOMAIN");
  return env && *env ? std::atoi(env) : fallback;
}

std::string OutDir(const std::string& name) {
  const fs::path dir = fs::current_path() / "mission_test_out" / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir.string();
}

std::string WriteScenario(const std::string& dir, double time_limit_s) {
  fs::create_directories(dir);
  const json scenario = {
      {"building",
       {{"rooms", 6}, {"length", 18.0}, {"resolution", 0.05}, {"seed", 3}, {"wall_cells", 3}}},
      {"robots", 3},
      {"speed", 0.0},
      {"seed", 1},
      {"time_limit_s", time_limit_s},
      {"strategy", "minpos"}};
  const std::string path = dir + "/../" + fs::path(dir).filename().string() + "_scenario.json";
  EXPECT_TRUE(io::WriteFileAtomically(path, scenario.dump(2)).ok());
  return path;
}

std::string Shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  pclose(pipe);
  return out;
}

MissionRun RunMission(
    std::vector<std::string> args, const std::string& out, int domain, std::chrono::seconds timeout,
    const std::function<void(process::ProcessGroup&, const std::string&)>& during) {
  std::vector<std::string> argv = {BinDir() + "/cartomatic", "mission"};
  argv.insert(argv.end(), args.begin(), args.end());
  for (const std::string& a :
       {std::string("--out"), out, std::string("--domain"), std::to_string(domain),
        std::string("--lockstep-timeout"), std::string("30")}) {
    argv.push_back(a);
  }
  fs::create_directories(fs::path(out).parent_path());
  const std::string log = out + ".log";
  process::ProcessGroup group;
  MissionRun run;
  Result<pid_t> pid = group.Spawn({.name = "mission", .argv = argv, .log_path = log});
  EXPECT_TRUE(pid.ok()) << pid.status().ToString();
  if (!pid.ok()) return run;
  if (during) during(group, log);
  run.exit = group.WaitAny(timeout);
  if (!run.exit) {
    ADD_FAILURE() << "cartomatic mission did not end within " << timeout.count() << " s";
    group.StopAll(std::chrono::seconds(20));
  }
  Result<std::string> text = io::ReadFileToString(log);
  run.log = text.ok() ? *text : "";
  Result<std::string> summary = io::ReadFileToString(out + "/summary.json");
  if (summary.ok()) run.summary = json::parse(*summary, nullptr, false);
  return run;
}

void ExpectNoOrphans(const json& summary) {
  ASSERT_TRUE(summary.contains("processes"));
  for (const json& p : summary["processes"]) {
    const int pid = p["pid"].get<int>();
    EXPECT_TRUE(p.contains("description")) << p.dump() << " has no recorded exit";
    EXPECT_NE(kill(pid, 0), 0) << p["name"] << " (pid " << pid << ") is still running";
  }
}

void ExpectOutputs(const std::string& out, int robots) {
  for (const char* f : {"scenario.json", "merged_map.pgm", "merged_map.yaml", "merged_map.png",
                        "coverage.csv", "coverage.png", "summary.json", "logs/sim.log"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  for (int r = 0; r < robots; ++r) {
    const std::string name = "robot_" + std::to_string(r);
    EXPECT_TRUE(fs::exists(out + "/trajectories/" + name + "_estimated.txt")) << name;
    EXPECT_TRUE(fs::exists(out + "/trajectories/" + name + "_truth.txt")) << name;
    EXPECT_TRUE(fs::exists(out + "/logs/" + name + ".log")) << name;
  }
}

double BundleMapArea(const std::string& bundle) {
  const std::string pgm = Shell("unzip -p " + bundle + " '*/map.pgm'");
  const std::string yaml = Shell("unzip -p " + bundle + " '*/map.yaml'");
  // The header: "P5", width, height, maxval, with '#' comments between them.
  std::vector<std::string> header;
  size_t at = 0;
  while (header.size() < 4 && at < pgm.size()) {
    if (std::isspace(static_cast<unsigned char>(pgm[at]))) {
      ++at;
    } else if (pgm[at] == '#') {
      at = pgm.find('\n', at);
      if (at == std::string::npos) break;
    } else {
      const size_t token_end = pgm.find_first_of(" \t\r\n", at);
      header.push_back(pgm.substr(at, token_end - at));
      at = token_end;
    }
  }
  const size_t width = header.size() == 4 ? std::stoul(header[1]) : 0;
  const size_t height = header.size() == 4 ? std::stoul(header[2]) : 0;
  const size_t data = at + 1;  // One whitespace after maxval.
  if (header.size() != 4 || header[0] != "P5" || width == 0 || pgm.size() < data + width * height) {
    ADD_FAILURE() << "map.pgm of " << bundle << " does not parse";
    return 0.0;
  }
  const size_t resolution_at = yaml.find("resolution:");
  if (resolution_at == std::string::npos) {
    ADD_FAILURE() << "map.yaml of " << bundle << " has no resolution";
    return 0.0;
  }
  const double resolution = std::atof(yaml.c_str() + resolution_at + 11);
  size_t known = 0;
  for (size_t i = data; i < data + width * height; ++i) {
    known += static_cast<uint8_t>(pgm[i]) != 205 ? 1 : 0;
  }
  return static_cast<double>(known) * resolution * resolution;
}

// Every keyframe each robot recorded is in the station's store and final map:
// recorded (the robot's own count, its stats.json) == stored for every robot,
// the count each robot announced with its final mode among them, and the
// bundle downloaded once the station's final map held them all.
void ExpectEveryKeyframeStored(const MissionRun& run, const std::string& out) {
  ASSERT_TRUE(run.summary["gcs"].contains("keyframes")) << run.log;
  const json& k = run.summary["gcs"]["keyframes"];
  EXPECT_TRUE(k["complete"].get<bool>()) << k.dump(2) << "\n" << run.log;
  EXPECT_TRUE(k["final_map"].get<bool>()) << k.dump(2) << "\n" << run.log;
  ASSERT_EQ(k["robots"].size(), 3u) << k.dump(2);
  uint64_t stored = 0;
  for (const json& r : k["robots"]) {
    const int robot = r["robot"];
    EXPECT_GT(r["recorded"].get<int>(), 5) << r.dump();
    EXPECT_EQ(r["stored"], r["recorded"]) << r.dump();
    EXPECT_EQ(r["missing"], 0) << r.dump();
    EXPECT_EQ(r["final"], r["recorded"]) << r.dump();  // Announced in its final mode.
    const json stats = json::parse(
        Shell("cat " + out + "/robot_" + std::to_string(robot) + "/stats.json"), nullptr, false);
    ASSERT_TRUE(stats.is_object()) << robot;
    EXPECT_EQ(stats["keyframes_recorded"], r["recorded"]) << robot;
    EXPECT_EQ(stats["journal"]["stored"], r["recorded"]) << robot;
    stored += r["stored"].get<uint64_t>();
  }
  EXPECT_EQ(k["in_map"].get<uint64_t>(), stored);
  // The final map the operator downloads is as large as what the robots
  // mapped in this very run (their merged tiles' coverage of the reachable
  // area): measured 1.00–1.02 over nine runs of the three cases
  // (docs/benchmarks.md); without the keyframes of a station's absence it
  // would be a third smaller.
  ASSERT_TRUE(run.summary["gcs"]["bundle"].is_string()) << run.log;
  const double area = BundleMapArea(run.summary["gcs"]["bundle"]);
  const double fleet =
      run.summary["coverage"].get<double>() * run.summary["reachable_area_m2"].get<double>();
  std::printf("station's final map %.1f m2, the robots' merged map %.1f m2 (ratio %.3f)\n", area,
              fleet, fleet > 0 ? area / fleet : 0.0);
  EXPECT_GT(area, 0.95 * fleet) << k.dump(2);
}

json WithoutWallClock(const json& j, const std::string& out) {
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    for (size_t at = s.find(out); at != std::string::npos; at = s.find(out))
      s.replace(at, out.size(), "OUT");
    return s;
  }
  if (j.is_array()) {
    json a = json::array();
    for (const json& e : j) a.push_back(WithoutWallClock(e, out));
    return a;
  }
  if (!j.is_object()) return j;
  json o = json::object();
  for (const auto& [key, value] : j.items()) {
    if (key.find("wall") != std::string::npos || key == "cpu_seconds" || key == "peak_memory_mb" ||
        key == "processes" || key == "real_time_factor" || key == "dds_domain" || key == "pid" ||
        // Lapses of a wall-clock liveliness lease (a stalled process on a loaded machine).
        key == "silences") {
      continue;
    }
    o[key] = WithoutWallClock(value, out);
  }
  return o;
}

std::string FileBytes(const std::string& path) {
  Result<std::string> text = io::ReadFileToString(path);
  EXPECT_TRUE(text.ok()) << path;
  return text.ok() ? *text : std::string();
}

}  // namespace cartomatic::mission_test
