// DDS fault injection for tests and measurements (issue 18 §6,
// docs/operations.md "DDS faults"): a Cyclone configuration that drops a share
// of every outgoing packet (Cyclone's Internal/Test/XmitLossiness, in packets
// per thousand), with the loopback settings of participant.cpp otherwise. Every
// process given it (CYCLONEDDS_URI) loses that share of what it sends, so a
// sample crossing the bus between two of them is lost with that probability
// per transmission; reliable topics retransmit, best-effort ones do not.
#ifndef CARTOMATIC_SHARED_DDS_FAULT_CONFIG_H_
#define CARTOMATIC_SHARED_DDS_FAULT_CONFIG_H_

#include <string>

#include "shared/core/status.h"

namespace cartomatic::dds {

inline constexpr double kMaxPacketLossPercent = 90.0;  // Beyond this nothing works anyway.

// The configuration's XML for `loss_percent` in [0, kMaxPacketLossPercent]
// (rounded to per mille); kInvalidArgument naming the value otherwise.
Result<std::string> LossyLoopbackXml(double loss_percent);

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_FAULT_CONFIG_H_
