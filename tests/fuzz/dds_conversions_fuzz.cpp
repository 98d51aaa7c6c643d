// DDS samples as they come off the wire: the first byte picks a topic of
// shared/msgs/cartomatic.idl, the rest is its XCDR1 payload. Cyclone's own
// normaliser (dds_stream_normalize_data, what a reader runs on a received
// sample) refuses malformed CDR; what it accepts is read into the C struct
// (dds_stream_read) and handed to the topic's FromMessage (shared/dds
// *conversions.h), which must return a value or an error, never crash,
// overflow or allocate beyond the message's limits.
// Seeds: tests/fuzz/seed_writer.cpp (one valid sample per topic).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstring>
#include <vector>

#include "shared/dds/conversions.h"
#include "shared/dds/rgbd_conversions.h"
#include "shared/dds/rgbd_keyframe_conversions.h"
#include "shared/msgs/cartomatic.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

using namespace cartomatic;

template <typename Msg>
void Drive(const dds_topic_descriptor_t& desc, const uint8_t* data, size_t size) {
  // Normalisation byte-swaps in place and needs 4-byte alignment: a copy.
  std::vector<uint32_t> words((size + 3) / 4 + 1, 0);
  std::memcpy(words.data(), data, size);
  char* buffer = reinterpret_cast<char*>(words.data());
  uint32_t offset = 0;
  if (!dds_stream_normalize_data(buffer, &offset, static_cast<uint32_t>(size), /*bswap=*/false,
                                 /*xcdr_version=*/1, desc.m_ops)) {
    return;
  }
  dds_istream_t in;
  dds_istream_init(&in, static_cast<uint32_t>(size), buffer, /*xcdr_version=*/1);
  Msg message;
  std::memset(&message, 0, sizeof(message));
  dds_stream_read(&in, reinterpret_cast<char*>(&message), desc.m_ops);
  dds_istream_fini(&in);
  dds::MessageLimits limits;
  limits.max_robots = 16;
  const auto result = dds::FromMessage(message, limits);
  if (!result.ok()) FUZZ_CHECK(!result.status().message().empty());
  dds_stream_free_sample(&message, desc.m_ops);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0 || size > (1u << 20)) return 0;
  const uint8_t* payload = data + 1;
  const size_t n = size - 1;
  switch (data[0] % 14) {
    case 0:
      Drive<cartomatic_msgs_SimClock>(cartomatic_msgs_SimClock_desc, payload, n);
      break;
    case 1:
      Drive<cartomatic_msgs_LaserScan>(cartomatic_msgs_LaserScan_desc, payload, n);
      break;
    case 2:
      Drive<cartomatic_msgs_TrackOdometry>(cartomatic_msgs_TrackOdometry_desc, payload, n);
      break;
    case 3:
      Drive<cartomatic_msgs_BatteryState>(cartomatic_msgs_BatteryState_desc, payload, n);
      break;
    case 4:
      Drive<cartomatic_msgs_Proximity>(cartomatic_msgs_Proximity_desc, payload, n);
      break;
    case 5:
      Drive<cartomatic_msgs_TrackCommand>(cartomatic_msgs_TrackCommand_desc, payload, n);
      break;
    case 6:
      Drive<cartomatic_msgs_RobotState>(cartomatic_msgs_RobotState_desc, payload, n);
      break;
    case 7:
      Drive<cartomatic_msgs_MapTile>(cartomatic_msgs_MapTile_desc, payload, n);
      break;
    case 8:
      Drive<cartomatic_msgs_Keyframe>(cartomatic_msgs_Keyframe_desc, payload, n);
      break;
    case 9:
      Drive<cartomatic_msgs_MissionCommand>(cartomatic_msgs_MissionCommand_desc, payload, n);
      break;
    case 10:
      Drive<cartomatic_msgs_GroundTruthPose>(cartomatic_msgs_GroundTruthPose_desc, payload, n);
      break;
    case 11:
      Drive<cartomatic_msgs_KeyframeRequest>(cartomatic_msgs_KeyframeRequest_desc, payload, n);
      break;
    case 12:
      Drive<cartomatic_msgs_RgbdImage>(cartomatic_msgs_RgbdImage_desc, payload, n);
      break;
    default:
      Drive<cartomatic_msgs_RgbdKeyframe>(cartomatic_msgs_RgbdKeyframe_desc, payload, n);
      break;
  }
  return 0;
}
