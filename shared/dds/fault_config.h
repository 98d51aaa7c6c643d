// DDS fault injection for tests and measurements (issue 18 §6,
// docs/operations.md "DDS faults"): a Cyclone configuration that drops a share
// of every outgoing packet (Cyclone's Internal/Test/XmitLossiness, in packets
// per thousand), with the loopback settings of participant.cpp otherwise. Every
// process given it (CYCLONEDDS_URI) loses that share of what it sends, so a
// sample crossing the bus between two of them is lost with that probability
// per transmission; reliable topics retransmit, best-effort ones do not. The
// reliable protocol's repair is made faster than Cyclone's defaults
// (HeartbeatInterval 20 ms instead of 100 ms, NackDelay 10 ms instead of 100 ms),
// as one would configure a lossy link: at 10 % loss a 3-robot lockstep mission
// ran at 0.52x real time with the defaults and about 1.3x with these.
//
// Fleet links only (issue 18 leftovers): on a real robot the sensor topics
// (simulator -> its own node: scans, odometry, proximity, the clock) never
// cross the radio, so the mission runner gives the simulator
// OnBoardLoopbackXml() (the same repair timing, no loss) and the lossy file to
// every other process: what the nodes, the station and the runner send is lost,
// what the simulator sends is not. Cyclone applies XmitLossiness per process
// (per domain instance) on transmit, hence the split by process.
#ifndef CARTOMATIC_SHARED_DDS_FAULT_CONFIG_H_
#define CARTOMATIC_SHARED_DDS_FAULT_CONFIG_H_

#include <string>

#include "shared/core/status.h"

namespace cartomatic::dds {

inline constexpr double kMaxPacketLossPercent = 90.0;  // Beyond this nothing works anyway.

// The configuration's XML for `loss_percent` in [0, kMaxPacketLossPercent]
// (rounded to per mille); kInvalidArgument naming the value otherwise.
Result<std::string> LossyLoopbackXml(double loss_percent);

// The configuration of the on-board links of a lossy mission: LossyLoopbackXml's
// loopback and repair settings with no loss.
std::string OnBoardLoopbackXml();

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_FAULT_CONFIG_H_
