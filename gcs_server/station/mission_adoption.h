// Which mission a ground station that started after it should adopt (issue 13
// item 5, docs/operations.md "A station that starts late"). The fleet's
// MissionCommand topic is transient-local (docs/protocol.md, `kMission`: keep
// last 16 per mission): a station that joins late receives the start of every
// mission whose writer is still up (the `cartomatic mission` runner that
// started it over DDS, or another station), then its aborts, in order.
//
// This collects those commands and hands back the newest start once it has
// settled (addressed starts come one per robot; the robots' durable states
// arrive alongside), so that the station creates the mission record with the
// fleet's mission id and asks the robots for the keyframes it lacks. A mission
// the station already knows, or has adopted or refused, is ignored.
//
// Pure, driven by the times it is given (the station clock), no I/O, not
// thread-safe (the station's lock guards it).
#ifndef CARTOMATIC_GCS_SERVER_STATION_MISSION_ADOPTION_H_
#define CARTOMATIC_GCS_SERVER_STATION_MISSION_ADOPTION_H_

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

struct MissionAdoptionOptions {
  // Station clock from the first start of a mission to its adoption: the
  // other robots' addressed starts and the fleet's states arrive meanwhile.
  Duration settle = std::chrono::seconds(1);
};

// A mission started before this station ran, as its start commands say.
struct AdoptableMission {
  uint32_t id = 0;
  std::vector<int> robots;  // Addressed robots, ascending; empty = every robot.
  std::optional<Duration> time_limit;
  std::string strategy;         // Empty = the nodes' default.
  std::optional<Time> started;  // Mission clock of the start, when stamped.
  bool aborted = false;         // Its abort is in the history too: it ended before.
};

class MissionAdoption {
 public:
  explicit MissionAdoption(const MissionAdoptionOptions& options = {}) : options_(options) {}

  // A MissionCommand seen on the bus at station time `now`. `known`: the
  // station knows this mission already (it runs it, resumed it, or it ended
  // here), so it is not to be adopted.
  void OnCommand(const MissionCommand& command, bool known, Time now);
  // The mission to adopt now, once settled; handed out once (its commands are
  // ignored afterwards, whether the station adopts it or refuses it).
  std::optional<AdoptableMission> Due(Time now);
  // Ignore `mission`'s commands from now on (the station started it itself).
  void Ignore(uint32_t mission) { ignored_.insert(mission); }
  bool pending() const { return pending_.has_value(); }

 private:
  struct Pending {
    AdoptableMission mission;
    bool all_robots = false;  // A start addressed to every robot was seen.
    Time first_seen{};
  };
  MissionAdoptionOptions options_;
  std::optional<Pending> pending_;
  std::set<uint32_t> ignored_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_MISSION_ADOPTION_H_
