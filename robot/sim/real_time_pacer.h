// Pacing simulated time against the wall clock. The Simulator itself never
// looks at a clock (it must stay deterministic); the runner (cartomatic-sim)
// asks a pacer how long to sleep between steps so that simulated time runs
// `speed_factor` times faster than wall time (1x on a demo, up to 100x in a
// headless mission). Pure: the runner passes both elapsed times in.
#ifndef CARTOMATIC_ROBOT_SIM_REAL_TIME_PACER_H_
#define CARTOMATIC_ROBOT_SIM_REAL_TIME_PACER_H_

#include <algorithm>

#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::sim {

// Immutable; safe for concurrent use.
class RealTimePacer {
 public:
  // REQUIRES: speed_factor > 0.
  explicit RealTimePacer(double speed_factor) : speed_factor_(speed_factor) {
    CARTO_CHECK(speed_factor > 0.0);
  }

  double speed_factor() const { return speed_factor_; }

  // The wall time that should have elapsed once `sim_elapsed` has been simulated.
  Duration WallTarget(Duration sim_elapsed) const {
    return FromSeconds(ToSeconds(sim_elapsed) / speed_factor_);
  }

  // How long to sleep before simulating further (zero when behind).
  Duration SleepFor(Duration sim_elapsed, Duration wall_elapsed) const {
    return std::max(Duration::zero(), WallTarget(sim_elapsed) - wall_elapsed);
  }

  // How far the simulation lags behind the requested speed (zero when on time).
  Duration Lag(Duration sim_elapsed, Duration wall_elapsed) const {
    return std::max(Duration::zero(), wall_elapsed - WallTarget(sim_elapsed));
  }

 private:
  double speed_factor_;
};

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_REAL_TIME_PACER_H_
