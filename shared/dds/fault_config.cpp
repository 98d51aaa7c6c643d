#include "shared/dds/fault_config.h"

#include <cmath>

namespace cartomatic::dds {

Result<std::string> LossyLoopbackXml(double loss_percent) {
  if (!std::isfinite(loss_percent) || loss_percent < 0.0 || loss_percent > kMaxPacketLossPercent) {
    return InvalidArgumentError("packet loss " + std::to_string(loss_percent) + " %: expected 0.." +
                                std::to_string(static_cast<int>(kMaxPacketLossPercent)) + " %");
  }
  const long per_mille = std::lround(loss_percent * 10.0);
  return "<CycloneDDS><Domain Id=\"any\">"
         "<General><Interfaces><NetworkInterface name=\"lo\" multicast=\"true\"/></Interfaces>"
         "<AllowMulticast>true</AllowMulticast></General>"
         "<SharedMemory><Enable>false</Enable></SharedMemory>"
         "<Tracing><Verbosity>none</Verbosity></Tracing>"
         // Repair sooner than Cyclone's defaults (heartbeats every 100 ms, NACKs
         // answered after 100 ms): with loss, a lockstep round waits for the
         // repair of every lost clock or command sample.
         "<Internal><HeartbeatInterval minsched=\"10 ms\">20 ms</HeartbeatInterval>"
         "<NackDelay>10 ms</NackDelay>"
         "<Test><XmitLossiness>" +
         std::to_string(per_mille) +
         "</XmitLossiness></Test></Internal>"
         "</Domain></CycloneDDS>\n";
}

std::string OnBoardLoopbackXml() { return LossyLoopbackXml(0.0).value(); }

}  // namespace cartomatic::dds
