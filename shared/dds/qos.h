// QoS profiles of the Cart-O-matic topics, in one place (docs/protocol.md has
// the table). Readers and writers of a topic use the same profile, so they are
// always compatible.
#ifndef CARTOMATIC_SHARED_DDS_QOS_H_
#define CARTOMATIC_SHARED_DDS_QOS_H_

#include <dds/dds.h>

#include <chrono>

namespace cartomatic::dds {

enum class QosProfile {
  kSimClock,     // Best effort, keep last 1.
  kSensor,       // Best effort, keep last sensor_depth per robot.
  kCommand,      // Reliable, keep last 1, deadline command_deadline.
  kState,        // Reliable, transient-local, keep last 1, automatic liveliness state_lease,
                 // no autodispose (a lost writer reads as kNoWriters).
  kMapTile,      // Reliable, transient-local, keep last 1 per tile, no autodispose.
  kKeyframe,     // Reliable, volatile, keep all within keyframe_max_samples.
  kMission,      // Reliable, transient-local, keep last mission_depth per mission.
  kGroundTruth,  // Best effort, keep last 1 per robot.
  kRequest,      // Reliable, volatile, keep last request_depth per robot.
};

// Durations are wall time (DDS timers), not mission time.
struct QosOptions {
  int sensor_depth = 2;                              // Keep-last depth of sensor topics.
  std::chrono::milliseconds command_deadline{200};   // 4 periods of the 20 Hz TrackCommand.
  std::chrono::milliseconds state_lease{2000};       // RobotState liveliness lease.
  int keyframe_max_samples = 256;                    // Keep-all bound, per robot.
  int mission_depth = 16;                            // Commands kept per mission id.
  std::chrono::milliseconds max_blocking_time{100};  // Reliable write on a full history.
  int request_depth = 4;                             // KeyframeRequests kept per robot.
  // Issue 17 §3: keep-last depth per instance of RobotState, MapTile and
  // GroundTruthPose (1 = the profiles'). An observer that only reads them
  // (cartomatic mission's runner) sets it deeper, so a busy moment overwrites
  // nothing it has not taken yet; writers keep 1 (late joiners get the last).
  int observer_depth = 1;
};

// RAII owner of a dds_qos_t. Move-only.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  static Qos Profile(QosProfile profile, const QosOptions& options = {});

  Qos(Qos&& other) noexcept : qos_(other.qos_) { other.qos_ = nullptr; }
  Qos& operator=(Qos&& other) noexcept;
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  ~Qos();

  const dds_qos_t* get() const { return qos_; }
  dds_qos_t* get() { return qos_; }

 private:
  dds_qos_t* qos_;
};

// Nanoseconds for the DDS API.
inline dds_duration_t ToDdsDuration(std::chrono::nanoseconds d) { return d.count(); }

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_QOS_H_
