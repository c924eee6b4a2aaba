#pragma once
// Events of a local run: peaks of the total kinetic energy above the noise floor (paper §3.3:
// "intensive events can be identified by noting the peaks of the kinetic energy curves").
// The rule is documented in docs/avalanche.md.
#include <Eigen/Core>
#include <vector>

#include "tidepile/core/vec.hpp"

namespace tidepile::avalanche {

/// Median of the values (the mean of the two middle ones for an even count); 0 when empty.
double median(const VecX& values);

/// The noise floor of a kinetic-energy series: median + mad_factor · 1.4826 · MAD (docs/avalanche.md).
double robust_baseline_J(const VecX& kinetic_J, double mad_factor);

/// What counts as an event (docs/avalanche.md).
struct EventRule {
  double relative_prominence = 1.0;  ///< a peak must exceed (1 + this) × max(its key col, level)
  double energy_floor_J = 0.0;       ///< the level is at least this
};

/// One event, as sample indices into the kinetic-energy series.
struct Event {
  Eigen::Index peak = 0;
  Eigen::Index first = 0;  ///< last sample at or below the level before the peak (or the split with the previous event)
  Eigen::Index last = 0;   ///< first sample at or below the level after the peak (or the split with the next event)
  double peak_J = 0;
  double key_col_J = 0;  ///< higher of the lowest points between the peak and the nearest higher sample on each side
};

/// Local maxima of `kinetic_J` (endpoints excluded) that rise above (1 + relative_prominence) ×
/// max(key col, level), level = max(baseline_J, energy_floor_J) at the peak's sample; in time order.
/// `baseline_J` holds one value per sample (a reference run's energy at the same time), or is given
/// as one value for all.
std::vector<Event> find_events(const VecX& kinetic_J, const VecX& baseline_J, const EventRule& rule);
std::vector<Event> find_events(const VecX& kinetic_J, double baseline_J, const EventRule& rule);

/// The snapshots that bracket [start_s, end_s]: the last at or before the start and the first at
/// or after the end, clamped to the first and last snapshot. `time_s` is sorted.
struct Bracket {
  Eigen::Index before = 0, after = 0;
};
Bracket bracket(const VecX& snapshot_time_s, double start_s, double end_s);

}  // namespace tidepile::avalanche
