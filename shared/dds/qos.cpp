#include "shared/dds/qos.h"

namespace cartomatic::dds {
namespace {

void Reliable(dds_qos_t* q, const QosOptions& o) {
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, ToDdsDuration(o.max_blocking_time));
}

// Cyclone serves late joiners of a transient-local writer from its history
// cache, whose depth is the durability-service history (not the history QoS):
// both must agree or late joiners get only the last sample of an instance.
void TransientLocal(dds_qos_t* q, int depth) {
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
}

}  // namespace

Qos& Qos::operator=(Qos&& other) noexcept {
  if (this != &other) {
    if (qos_ != nullptr) dds_delete_qos(qos_);
    qos_ = other.qos_;
    other.qos_ = nullptr;
  }
  return *this;
}

Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos Qos::Profile(QosProfile profile, const QosOptions& o) {
  Qos qos;
  dds_qos_t* q = qos.get();
  switch (profile) {
    case QosProfile::kSimClock:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case QosProfile::kSensor:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, o.sensor_depth);
      break;
    case QosProfile::kCommand:
      Reliable(q, o);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_deadline(q, ToDdsDuration(o.command_deadline));
      break;
    case QosProfile::kState:
      Reliable(q, o);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, o.observer_depth);
      TransientLocal(q, 1);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, ToDdsDuration(o.state_lease));
      // A lost writer must read as "no writers", not as "disposed": a node
      // that leaves deliberately disposes its instance (Writer::Dispose).
      dds_qset_writer_data_lifecycle(q, false);
      break;
    case QosProfile::kMapTile:
      Reliable(q, o);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, o.observer_depth);
      TransientLocal(q, 1);
      // The map of a robot that died stays valid: its tiles are not disposed.
      dds_qset_writer_data_lifecycle(q, false);
      break;
    case QosProfile::kKeyframe:
      // Volatile: a keep-all transient-local history would never empty and
      // block the writer once full. The GCS runs before the robots start.
      Reliable(q, o);
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
      dds_qset_resource_limits(q, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                               o.keyframe_max_samples);
      break;
    case QosProfile::kMission:
      Reliable(q, o);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, o.mission_depth);
      TransientLocal(q, o.mission_depth);
      break;
    case QosProfile::kGroundTruth:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, o.observer_depth);
      break;
    case QosProfile::kRequest:
      // Volatile: a request is re-sent every period while keyframes are missing,
      // so an old one is worth nothing to a node that joins later.
      Reliable(q, o);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, o.request_depth);
      break;
  }
  return qos;
}

}  // namespace cartomatic::dds
