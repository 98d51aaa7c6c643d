// `minirex-node`: one MiniRex's on-board software on DDS (robot/node wired by
// robot/node_dds/minirex_node.h): Slam-O-matic, MinPos exploration, 4D A*, control and the
// mission state machine.
//
//   minirex-node --robot 2 --start 1.5,3.0,0 [--config node.json] [--domain 7] [--out DIR]
//                [--journal DIR] [--upload-rate N]
//
// It waits idle for a MissionCommand start and runs until SIGINT/SIGTERM.
// Exit codes: 0 clean stop, 2 bad flags or config, 1 a runtime failure.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "robot/node/robot_node_options_json.h"
#include "robot/node_dds/minirex_node.h"
#include "robot/perception/object_classifier.h"
#include "shared/core/exit_codes.h"
#include "shared/dds/participant.h"
#include "shared/io/file_util.h"
#include "shared/io/text_fields.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::apps {
namespace {

int Fail(const Status& s, int code) {
  std::fprintf(stderr, "minirex-node: error: %s\n", s.ToString().c_str());
  return code;
}

Result<Pose2> ParseStart(const std::string& text) {
  std::string spaced = text;
  std::replace(spaced.begin(), spaced.end(), ',', ' ');
  std::vector<std::string_view> fields;
  io::SplitFields(spaced, &fields);
  if (fields.size() != 3) {
    return InvalidArgumentError("--start '" + text + "': expected X,Y,THETA (m, m, rad)");
  }
  double v[3];
  for (int k = 0; k < 3; ++k) {
    const std::optional<double> d = io::ParseDouble(fields[k]);
    if (!d || !std::isfinite(*d)) {
      return InvalidArgumentError("--start '" + text + "': field " + std::to_string(k + 1) +
                                  " is not a number");
    }
    v[k] = *d;
  }
  return Pose2(v[0], v[1], v[2]);
}

int Main(int argc, char** argv) {
  CLI::App app{"minirex-node: one robot of the Cart-O-matic fleet on DDS"};
  node_dds::MinirexNodeOptions options;
  std::string start = "0,0,0";
  std::string config;
  int domain = -1;
  app.add_option("--robot", options.robot, "This robot's id")->required();
  app.add_option("--start", start, "Known start pose in the mission frame: X,Y,THETA")->required();
  app.add_option("--config", config, "JSON file of node options (docs/operations.md)");
  app.add_option("--domain", domain, "DDS domain id (default: $CARTOMATIC_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0, static_cast<int>(dds::kMaxDomainId)));
  app.add_option("--max-robots", options.max_robots, "Highest robot id + 1 accepted on the wire");
  app.add_option("--out", options.out_dir, "Write map, trajectory and stats here at exit");
  app.add_option("--journal", options.journal_dir,
                 "Keep the keyframes in DIR/keyframes.kfj (default: OUT/robot_N with --out)");
  app.add_option("--upload-rate", options.upload.rate,
                 "Keyframes per wall second re-sent to the ground station on its request");
  bool rgbd = false;
  app.add_flag("--rgbd", rgbd,
               "This robot has a Kinect (RgbdImage): calibrate it at the mission's start "
               "(overrides the config's \"rgbd\")");
  std::string radio_cut;
  app.add_option("--radio-cut", radio_cut,
                 "Fault hook: AT:FOR simulated seconds after the mission's start, no fleet "
                 "traffic (docs/operations.md \"DDS faults\")");
  std::string object_model;  // Issue 16.
  app.add_option("--object-model", object_model,
                 "Object classifier (YAML, `cartomatic objects-train --out`): detect and "
                 "classify objects on the RGB-D keyframes");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }

  Result<Pose2> pose = ParseStart(start);
  if (!pose.ok()) return Fail(pose.status(), 2);
  options.start = *pose;
  if (!config.empty()) {
    Result<std::string> text = io::ReadFileToString(config);
    if (!text.ok()) return Fail(text.status(), 2);
    const nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return Fail(InvalidArgumentError(config + ": not valid JSON"), 2);
    Result<node::RobotNodeOptions> parsed = node::ParseRobotNodeOptions(j);
    if (!parsed.ok()) return Fail(parsed.status().WithContext(config), 2);
    options.node = *parsed;
  }
  if (rgbd) options.node.rgbd = true;
  if (!radio_cut.empty()) {
    const size_t colon = radio_cut.find(':');
    const std::optional<double> at =
        colon == std::string::npos ? std::nullopt : io::ParseDouble(radio_cut.substr(0, colon));
    const std::optional<double> off =
        colon == std::string::npos ? std::nullopt : io::ParseDouble(radio_cut.substr(colon + 1));
    if (!at || !off || !std::isfinite(*at) || !std::isfinite(*off) || *at < 0 || *off <= 0 ||
        *at + *off > 86400) {
      return Fail(InvalidArgumentError("--radio-cut '" + radio_cut +
                                       "': expected AT:FOR, simulated seconds, AT >= 0, FOR > 0, "
                                       "within a day"),
                  2);
    }
    options.radio_cut = std::make_pair(*at, *off);
  }
  if (!object_model.empty()) {  // Issue 16.
    Result<std::string> text = io::ReadFileToString(object_model);
    if (!text.ok()) return Fail(text.status().WithContext("--object-model"), 2);
    Result<perception::ObjectClassifier> model = perception::ObjectClassifier::Deserialize(*text);
    if (!model.ok()) return Fail(model.status().WithContext(object_model), 2);
    options.object_classifier =
        std::make_shared<const perception::ObjectClassifier>(std::move(model).value());
  }
  if (domain >= 0) {
    options.domain = static_cast<uint32_t>(domain);
  } else {
    Result<uint32_t> d = dds::DomainIdFromEnvironment();
    if (!d.ok()) return Fail(d.status(), 2);
    options.domain = *d;
  }

  process::ShutdownSignal shutdown;  // Before the DDS threads start.
  Result<std::unique_ptr<node_dds::MinirexNode>> node = node_dds::MinirexNode::Create(options);
  if (!node.ok()) {
    return Fail(node.status(), ExitCodeFor(node.status()));
  }
  const Status run = (*node)->Run(shutdown);
  if (!run.ok()) return Fail(run, 1);
  std::fprintf(stderr, "minirex-node %d: stopped\n", options.robot);
  return 0;
}

}  // namespace
}  // namespace cartomatic::apps

int main(int argc, char** argv) { return cartomatic::apps::Main(argc, argv); }
