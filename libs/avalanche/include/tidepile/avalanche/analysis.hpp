#pragma once
// The whole avalanche analysis of one local run (docs/avalanche.md): events from the kinetic
// energy, the grains each event displaced, what the whole encounter displaced, and the pile's shape
// before and after.
#include <optional>
#include <string>
#include <vector>

#include "tidepile/avalanche/events.hpp"
#include "tidepile/avalanche/motion.hpp"
#include "tidepile/avalanche/safety.hpp"
#include "tidepile/avalanche/shape.hpp"

namespace tidepile::avalanche {

/// The energy samples of a local run (local.h5 /series), kinetic = translational + rotational.
struct Series {
  VecX time_s, forcing_time_s, kinetic_J, planet_distance_m;
  VecX site_slope_rad;  ///< θ of F_E at the site at each sample (local.h5 /series/slope_angle); may be empty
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
  std::optional<double> pile_mu_s;  ///< the pile's static friction, when its sandpile.h5 is given
  /// The pile's noise floor: the largest kinetic energy of the hold after a quiet start (none
  /// without one: the hold then holds the build's own settling, not noise).
  std::optional<double> noise_floor_J;
  /// The planet's azimuth in the floor plane (LOC, from x toward y) at perigee, when the forcing is given.
  std::optional<double> planet_azimuth_at_perigee_rad;
};

/// What a reference run of the same pile (local.h5 written with no_flyby) gives the analysis.
struct Reference {
  VecX level_J;            ///< reference_level_J at each of the run's window samples
  MatN3 final_position_m;  ///< its last snapshot: where the grains end without the planet
};

struct Settings {
  double mad_factor = 5.0;
  double reference_window_s = 60.0;  ///< a reference run's level at t: its largest energy within ±this of t
  double noise_floor_factor = 1.0;   ///< the level is at least this × the run's noise floor (0: not used)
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
  double baseline_J = 0;        ///< the robust floor (median + k MAD of the window)
  std::string baseline_source;  ///< "robust", or "reference" (the floor or the reference's level, the higher)
  VecX level_J;                 ///< what each window sample's events are measured against
  double peak_J = 0, peak_forcing_time_s = 0, peak_planet_distance_m = 0;
  std::vector<EventReport> events;
  Bracket encounter_snapshots;  ///< the first snapshot of the window and the last one
  Motion encounter;
  std::int64_t free_grains = 0;
  PileShape before, after;
  /// With a reference run: the grains whose end-of-window positions in the two runs lie more than
  /// the threshold apart (what the planet did, beyond what the pile did by itself: its relaxation
  /// after the hold moves the same grains in both), and the pile's shape at the reference's end.
  /// The classification then rests on these.
  std::optional<Motion> against_reference;
  std::optional<PileShape> reference_after;
  RadialBins bins;
  VecX height_before_m, height_after_m;
  Outcome outcome = Outcome::none;
  double max_site_slope_change_rad = 0;                 ///< over the window, at the site (0 without the slope series)
  std::optional<SafetyCheck> safety;                    ///< the paper's Eq. 8, when the pile's μ_s is known
  std::optional<double> planet_azimuth_at_perigee_rad;  ///< the run's, when its forcing was given
};

/// A reference run's level at each sample of `run`'s window: the reference's largest kinetic energy
/// within ±half_width_s of the same simulation time (docs/avalanche.md). The two runs share their
/// schedule until the forcing differs, so what the pile does without the planet (its relaxation
/// after the hold above all) is measured away at the time it happens. InputError naming
/// `source_name` when the reference's samples are not at the run's times, or its window is too short.
VecX reference_level_J(const LocalRun& run, const LocalRun& reference, double half_width_s,
                       const std::string& source_name);

/// Events against max(robust floor, reference level) when a reference is given, else against the
/// robust floor; with a reference, the displacements against its end state classify the outcome.
/// InputError when the window holds fewer than 3 energy samples or fewer than 2 snapshots.
Analysis analyse(const LocalRun& run, const Settings& settings, const std::optional<Reference>& reference,
                 const std::string& source_name);

}  // namespace tidepile::avalanche
