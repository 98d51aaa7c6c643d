// The station's mission clock from the robots' stamps (harden5, issue 18 §3
// "stamps in DDS samples"). The station has no clock of the mission's own: it
// follows the newest stamp it hears (simulated time in lockstep, wall time on
// hardware), and the mission's time limit runs on it. On main one sample with
// a stamp far ahead (a robot's broken clock, a forged participant) moved that
// clock past the limit and ended the mission. Here a stamp more than
// `max_lead` ahead of the clock moves it only as far as another robot's own
// stamps corroborate: one robot cannot jump the mission's time; the whole
// fleet can (after a pause of the station, every robot is ahead, and the
// second one to report takes the clock with it). With a single robot heard
// there is no second opinion and its stamps are taken as they come.
// Stamps going backwards never move the clock back. Not thread-safe (the
// station's lock).
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_CLOCK_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_CLOCK_H_

#include <chrono>
#include <cstdint>
#include <map>
#include <vector>

#include "shared/core/time.h"

namespace cartomatic::gcs {

struct MissionClockOptions {
  // How far one robot may run ahead of the clock on its own. Above a lockstep
  // mission's spread between robots (a fraction of a second) and below any
  // mission's time limit.
  Duration max_lead = std::chrono::seconds(60);
};

class MissionClock {
 public:
  explicit MissionClock(MissionClockOptions options = {}) : options_(options) {}

  // Robot `robot`'s stamp; returns the clock afterwards.
  Time Observe(int robot, Time stamp);
  // At least `t` (the store's newest row when a mission resumes).
  void AtLeast(Time t) { now_ = std::max(now_, t); }
  Time Now() const { return now_; }

  // Stamps that could not move the clock as far as they asked, in all.
  int64_t refused() const { return refused_; }
  // Robots whose stamps are still ahead of the clock by more than max_lead
  // and were already refused before the previous call, each once (one alert
  // per robot). The wait of one call (one station tick) keeps a pause of the
  // whole fleet from raising one: its first robot back is refused until the
  // second corroborates it, which takes a burst of samples, not a tick.
  struct Refusal {
    int robot = 0;
    Duration ahead{};
  };
  std::vector<Refusal> TakeNewRefusals();

 private:
  MissionClockOptions options_;
  Time now_{};
  std::map<int, Time> latest_;            // Newest stamp per robot (ids bounded by the fleet).
  std::map<int, int64_t> suspect_since_;  // Robot -> generation of its first refusal.
  std::map<int, bool> reported_;
  int64_t generation_ = 0;  // Calls of TakeNewRefusals.
  int64_t refused_ = 0;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_CLOCK_H_
