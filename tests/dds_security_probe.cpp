// One participant of the DDS Security test (tests/dds_security_test.sh,
// docs/operations.md "DDS Security"), on the raw Cyclone API so that it runs
// with whatever CYCLONEDDS_URI gives it (secured, another CA's identity, or
// none):
//   listen SECONDS  reads MissionCommand for that long; prints
//                   "received N commands, M writers matched"
//   send SECONDS    writes a MISSION_ABORT every 100 ms for that long; prints
//                   "sent N commands, M readers matched"
// Exit 0 when it ran (whatever it received); 3 when the participant could not
// be created (a secured configuration refused, e.g. a bad certificate).
#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "shared/msgs/cartomatic.h"

int main(int argc, char** argv) {
  if (argc != 3 || (std::strcmp(argv[1], "listen") != 0 && std::strcmp(argv[1], "send") != 0)) {
    std::fprintf(stderr, "usage: %s listen|send SECONDS (domain: $CARTOMATIC_DDS_DOMAIN)\n",
                 argv[0]);
    return 2;
  }
  const bool send = std::strcmp(argv[1], "send") == 0;
  const double seconds = std::atof(argv[2]);
  const char* domain_env = std::getenv("CARTOMATIC_DDS_DOMAIN");
  const dds_domainid_t domain = domain_env ? std::atoi(domain_env) : 0;
  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  if (participant < 0) {
    std::printf("participant refused: %s\n", dds_strretcode(participant));
    return 3;
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  const dds_entity_t topic = dds_create_topic(participant, &cartomatic_msgs_MissionCommand_desc,
                                              "cartomatic/MissionCommand", qos, nullptr);
  if (topic < 0) {
    std::printf("topic refused: %s\n", dds_strretcode(topic));
    return 3;
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1e3));
  int count = 0;
  int matched = 0;
  if (send) {
    const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
    if (writer < 0) {
      std::printf("writer refused: %s\n", dds_strretcode(writer));
      return 3;
    }
    while (std::chrono::steady_clock::now() < deadline) {
      cartomatic_msgs_MissionCommand m;
      std::memset(&m, 0, sizeof(m));
      m.mission_id = 1;
      m.command = cartomatic_msgs_MISSION_ABORT;
      m.robot_id = cartomatic_msgs_ALL_ROBOTS;
      if (dds_write(writer, &m) == DDS_RETCODE_OK) ++count;
      dds_publication_matched_status_t status;
      if (dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK) {
        matched = std::max(matched, static_cast<int>(status.current_count));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::printf("sent %d commands, %d readers matched\n", count, matched);
  } else {
    const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
    if (reader < 0) {
      std::printf("reader refused: %s\n", dds_strretcode(reader));
      return 3;
    }
    while (std::chrono::steady_clock::now() < deadline) {
      void* samples[8] = {};
      dds_sample_info_t infos[8];
      const int n = dds_take(reader, samples, infos, 8, 8);
      for (int k = 0; k < n; ++k) {
        if (infos[k].valid_data) ++count;
      }
      if (n > 0) dds_return_loan(reader, samples, n);
      dds_subscription_matched_status_t status;
      if (dds_get_subscription_matched_status(reader, &status) == DDS_RETCODE_OK) {
        matched = std::max(matched, static_cast<int>(status.current_count));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::printf("received %d commands, %d writers matched\n", count, matched);
  }
  std::fflush(stdout);
  dds_delete_qos(qos);
  dds_delete(participant);
  return 0;
}
