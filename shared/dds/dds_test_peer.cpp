// A tiny RobotState writer in its own process, for the liveliness test: it
// writes robot <robot_id>'s state every 100 ms until it is killed.
// Usage: dds_test_peer <domain_id> <robot_id>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "shared/dds/conversions.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"

int main(int argc, char** argv) {
  using namespace cartomatic;
  using namespace cartomatic::dds;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <domain_id> <robot_id>\n", argv[0]);
    return 2;
  }
  const auto domain = static_cast<uint32_t>(std::atoi(argv[1]));
  const int robot = std::atoi(argv[2]);
  auto participant = Participant::Create(domain);
  if (!participant.ok()) {
    std::fprintf(stderr, "%s\n", participant.status().ToString().c_str());
    return 1;
  }
  auto topic = Topic<cartomatic_msgs_RobotState>::Create(*participant);
  if (!topic.ok()) return 1;
  auto writer = Writer<cartomatic_msgs_RobotState>::Create(*participant, *topic);
  if (!writer.ok()) return 1;
  RobotStatus status;
  status.robot = robot;
  status.mode = RobotMode::kExploring;
  for (int i = 0;; ++i) {
    status.stamp = cartomatic::Time(std::chrono::milliseconds(100 * i));
    if (!writer->Write(ToMessage(status)).ok()) return 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}
