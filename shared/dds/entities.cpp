#include "shared/dds/entities.h"

namespace cartomatic::dds {

SampleInfo ToSampleInfo(const dds_sample_info_t& info) {
  SampleInfo out;
  out.valid_data = info.valid_data;
  switch (info.instance_state) {
    case DDS_IST_ALIVE:
      out.instance_state = InstanceState::kAlive;
      break;
    case DDS_IST_NOT_ALIVE_DISPOSED:
      out.instance_state = InstanceState::kDisposed;
      break;
    case DDS_IST_NOT_ALIVE_NO_WRITERS:
      out.instance_state = InstanceState::kNoWriters;
      break;
  }
  out.source_timestamp_ns = info.source_timestamp;
  out.instance_handle = info.instance_handle;
  out.publication_handle = info.publication_handle;
  return out;
}

}  // namespace cartomatic::dds
