#pragma once
// Stage two of the paper's method (§3.3): a sandpile driven through the encounter in the LOC
// frame of a surface site. The driver, its schedule of outputs and its exact checkpoints.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "tidepile/core/vec.hpp"
#include "tidepile/dem/grain_sleep.hpp"
#include "tidepile/dem/simulation.hpp"
#include "tidepile/frames/local_frame_force.hpp"
#include "tidepile/local/quiet_start.hpp"

namespace tidepile::local {

/// The encounter window in forcing time (the flyby record's, t = 0 at perigee).
struct Window {
  double start_s = 0;
  double end_s = 0;
};

/// From planet distances: the last inbound time the planet is beyond `start_m` and the first
/// outbound time it is beyond `end_m` (linear interpolation between samples). InputError when the
/// record does not reach that far, naming the distance the record starts or ends at.
Window window_from_distances(const VecX& time_s, const VecX& distance_m, double start_m, double end_m);

/// When to record: steps of the energy samples and of the snapshots (both include 0 and the end).
struct Schedule {
  double dt_s = 0;
  std::int64_t total_steps = 0;
  std::int64_t energy_every_steps = 1;
  std::vector<std::int64_t> snapshot_steps;  ///< sorted, unique
};

/// Snapshots at start and end, every `interval_s` of simulated time, and every `dense_interval_s`
/// within ±dense_half_width_s of the forcing time `dense_centre_s` (perigee).
/// Sanity bounds of one run: 1e12 steps (years at today's rates), 1e6 snapshots, 1e8 energy
/// samples (memory: a snapshot holds every grain's position and velocity).
inline constexpr double max_steps = 1e12, max_snapshots = 1e6, max_energy_samples = 1e8;

/// InputError (before allocating anything) when the run exceeds those bounds.
Schedule make_schedule(double dt_s, double duration_s, double energy_interval_s, double interval_s,
                       double dense_interval_s, double dense_centre_s, double dense_half_width_s,
                       const frames::ForcingClock& clock);

struct EnergySample {
  double time_s = 0, forcing_time_s = 0;
  double kinetic_translational_J = 0, kinetic_rotational_J = 0;
  double max_speed_m_s = 0, planet_distance_m = 0;
  double energy_balance_J = 0;  ///< Energies::balance(): constant up to the integration error
};
static constexpr int energy_sample_fields = 7;

struct Snapshot {
  std::int64_t step = 0;
  double time_s = 0, forcing_time_s = 0;
  MatN3 position_m, velocity_m_s;
};

/// Quiescence (issue 31, lever 2). The pile is looked at every sample_every_steps. A pile whose
/// kinetic energy stayed at most kinetic_energy_J at quiet_looks looks in a row falls asleep: its
/// steps are skipped (dem::Simulation::sleep_steps) until the effective gravity at the site has
/// changed by more than wake_change of its magnitude since it fell asleep; then it is integrated
/// again from where it stood, under the forcing of that time. kinetic_energy_J = 0: off, every step
/// is integrated exactly as without it.
///
/// Grain quiescence (make_scene given): a pile that is not quiet as a whole but whose motion sits
/// in a few grains holds the rest still. The grains louder than the grain level (grain_kinetic_energy_J)
/// at one of the last quiet_looks looks, with halo_rings rings of their neighbours, are integrated in
/// a scene of their own (made by make_scene) in which the particles they can touch stand fixed;
/// all others are frozen, their springs kept. The pile is merged back at every recording point,
/// when a grain of the moving set's rim (one that touches a frozen grain) grows loud (the set
/// grows around it), or when the forcing changed by wake_change (all thaw).
struct Quiescence {
  double kinetic_energy_J = 0;
  /// The grain level: a grain above it is loud. 0: kinetic_energy_J / (free grains), the pile's
  /// level shared out. A wake's step in the forcing rings a hundred grains just above that share
  /// while the exact run keeps all but the moving few below it, so grain quiescence pays more at
  /// a level of its own (docs/local.md, "The grain level").
  double grain_kinetic_energy_J = 0;
  double wake_change = 0;
  /// A nap of the whole pile ends at this relative change instead (0: wake_change). A sleeping pile
  /// is behind the forcing as a whole and takes a larger step up at once; a moving set's frozen
  /// rim falls behind the grains it holds, which feel the forcing all along, so a thaw stays at
  /// wake_change (docs/local.md, "The nap's own wake").
  double nap_wake_change = 0;
  /// forcing time between two looks at the forcing while asleep: a pile wakes up to this late
  double wake_probe_s = 1.0;
  /// steps between two looks at the kinetic energy while awake
  std::int64_t sample_every_steps = 1024;
  /// looks in a row at most that quiet before the pile (or a grain) counts as at rest
  int quiet_looks = 3;
  /// makes the local scene over these particles (the stage's own scene factory); empty: whole-pile
  /// quiescence only
  dem::SceneFactory make_scene;
  int halo_rings = 2;
  /// a moving set larger than this fraction of the free grains is integrated in the whole scene
  double max_moving_fraction = 0.25;
  /// The settle after a wake: during the first look after the pile woke (or thawed), the grains
  /// that stood still are damped at this rate (their velocities and spins decay as exp(−rate t)),
  /// so that they take up the forcing they slept through without ringing (the exact run's forcing
  /// rises smoothly, a wake's is a step). 0: no settle.
  double wake_damping_1_s = 0;
  /// The free spins (dem::free_spins: those no contact acts on or feels, constant in the exact run)
  /// stay out of the looks' kinetic energies and are kept through naps, freezes and settles; false:
  /// every spin counts, and a nap or a freeze zeroes it (docs/local.md, "Free spins").
  bool keep_free_spins = false;
};

/// Where quiescence stands (part of a checkpoint, so a resume sleeps and wakes as the run would).
struct SleepState {
  bool asleep = false;
  /// the forcing time at which it fell asleep, or at which grains were last frozen
  double asleep_since_forcing_time_s = 0;
  std::int64_t slept_steps = 0;       ///< steps skipped so far
  std::int64_t naps = 0;              ///< times it fell asleep
  std::int64_t pile_quiet_looks = 0;  ///< looks in a row at which the pile was quiet
  /// per particle of the scene: looks in a row at which the grain was quiet (empty before the first)
  std::vector<std::int64_t> grain_quiet_looks;
  /// per particle of the scene: 1 when grain quiescence holds it still (empty when none is)
  std::vector<std::uint8_t> frozen;
  double moving_grain_steps = 0;  ///< Σ over integrated steps of the grains integrated in it
};

/// What a run records; with the engine's RestartState it is everything a resume needs.
struct Record {
  QuietStartOutcome quiet;                     ///< of the quiet start before step 0 (zeros when there was none)
  std::optional<QuietStartState> quiet_state;  ///< what it left at step 0 (none without a quiet start)
  SleepState sleep;
  std::vector<EnergySample> energy;
  std::vector<Snapshot> snapshots;
};

/// Advances `sim` from its current step to schedule.total_steps, recording at the scheduled steps.
/// `checkpoint(record)` is called at recording points once `checkpoint_interval_s` of wall time has
/// passed since the last one (its result cannot depend on when: the steps are the same). A resumed
/// run passes the wall time of its earlier segments, which its progress line counts.
/// With `quiescence` on, a quiet pile sleeps between the recording points (Quiescence).
void run(dem::Simulation& sim, const Schedule& schedule, const frames::ForcingClock& clock,
         const frames::SiteInterpolant& forcing, Record& record, double checkpoint_interval_s,
         const std::function<void(const Record&)>& checkpoint, double earlier_wall_s = 0,
         const Quiescence& quiescence = {});

/// Largest displacement of a free grain between two snapshots, in metres and in its radii.
struct Displacement {
  double max_m = 0, max_over_radius = 0;
  std::int64_t grains_beyond_tenth_radius = 0;
};
Displacement displacement(const MatN3& before_m, const MatN3& after_m, const dem::Particles& grains);

}  // namespace tidepile::local
