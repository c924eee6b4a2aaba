#pragma once
// The whole avalanche analysis of one local run (docs/avalanche.md): events from the kinetic
// energy, the grains each event displaced, what the whole encounter displaced, and the pile's shape
// before and after.
#include <optional>
#include <string>
#include <vector>

#include "tidepile/avalanche/events.hpp"
#include "tidepile/avalanche/motion.hpp"
#include "tidepile/avalanche/shape.hpp"

namespace tidepile::avalanche {

/// The energy samples of a local run (local.h5 /series), kinetic = translational + rotational.
struct Series {
  VecX time_s, forcing_time_s, kinetic_J, planet_distance_m;
  /// The samples at simulation times at or after `start_s`.
  [[nodiscard]] Series from(double start_s) const;
};

/// Snapshots of a local run, in time order (local.h5 /snapshots, /snapshot_times).
struct Snapshots {
  VecX time_s, forcing_time_s;
  std::vector<MatN3> position_m;
};

/// What the analysis reads.
struct LocalRun {
  Series series;
  Snapshots snapshots;
  Grains grains;
  /// Simulation time the window starts: the hold's end less half a time step (local's hold-end
  /// snapshot lies at the nearest step, which may be just before it).
  double window_start_s = 0;
};

struct Settings {
  double mad_factor = 5.0;
  EventRule events;
  MotionRule motion;
  granular::ConeFitBand slope_fit_band;
  double profile_bin_width_over_radius = 4.0;  ///< in mean free-grain radii
  ClassificationRule classification;
};

struct EventReport {
  Event samples;  ///< indices into the window's series
  double peak_time_s = 0, peak_forcing_time_s = 0, planet_distance_m = 0;
  double start_time_s = 0, end_time_s = 0;
  Bracket snapshots;  ///< indices into the run's snapshots
  Motion motion;
};

struct Analysis {
  double baseline_J = 0;
  std::string baseline_source;  ///< "robust" or "reference"
  double peak_J = 0, peak_forcing_time_s = 0, peak_planet_distance_m = 0;
  std::vector<EventReport> events;
  Bracket encounter_snapshots;  ///< the first snapshot of the window and the last one
  Motion encounter;
  std::int64_t free_grains = 0;
  PileShape before, after;
  RadialBins bins;
  VecX height_before_m, height_after_m;
  Outcome outcome = Outcome::none;
};

/// A reference run's noise level: the largest kinetic energy of its window once the decaying tail
/// of the re-equilibration at the window's start has passed (docs/avalanche.md). InputError naming
/// `source_name` when its window is too short (as for analyse).
double reference_level_J(const LocalRun& reference, const std::string& source_name);

/// `reference_level_J`: the baseline when a reference run is given; otherwise the robust one.
/// InputError when the window holds fewer than 3 energy samples or fewer than 2 snapshots.
Analysis analyse(const LocalRun& run, const Settings& settings, std::optional<double> reference_level_J,
                 const std::string& source_name);

}  // namespace tidepile::avalanche
