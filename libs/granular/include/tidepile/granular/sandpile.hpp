#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tidepile/dem/material.hpp"
#include "tidepile/dem/particles.hpp"
#include "tidepile/dem/simulation.hpp"
#include "tidepile/granular/radius_distribution.hpp"
#include "tidepile/granular/rough_floor.hpp"

namespace tidepile::granular {

/// The funnel (docs/sandpile.md): a cone frustum from the outlet (radius outlet_radius_m, at
/// outlet_height_m above the floor plane z = 0) up to top_radius_m over cone_height_m, continued by a
/// cylinder (the hopper) of radius top_radius_m and length hopper_height_m, both on the z axis.
struct Funnel {
  double outlet_height_m = 0;
  double outlet_radius_m = 0;
  double top_radius_m = 0;
  double cone_height_m = 0;
  double hopper_height_m = 0;  ///< set by the builder to hold the release layers
};

/// When a pile counts as settled: translational kinetic energy per free grain below the threshold at every check
/// for hold_time_s, with checks every check_interval_s; not settled by max_time_s is an error.
struct SettleCriterion {
  double kinetic_energy_per_grain_J = 0;
  double hold_time_s = 0;
  double check_interval_s = 0;
  double max_time_s = 0;
};

/// Material indices of a sandpile scene (the build's, and the local stage's that rebuilds it): the
/// pile's grains, and the ground (the floor plane; the floor spheres when floor_of_ground_material).
inline constexpr int pile_material_index = 0, ground_material_index = 1;

struct SandpileConfig {
  dem::Material material;
  /// Material of the floor plane under the rough disk: only grains that ran off the disk touch it,
  /// and a frictional ground stops them (a frictionless grain on a frictionless plane never settles).
  dem::Material ground_material;
  /// The rigid floor spheres are of the ground material (else of the pile's material).
  bool floor_of_ground_material = false;
  PowerLawRadii radii;
  double density_kg_m3 = 0;
  double gravity_m_s2 = 0;  ///< magnitude, along -z
  std::size_t free_grains = 0;
  double floor_radius_m = 0;
  Funnel funnel;
  double lattice_gap = 0.1;       ///< release-site spacing = 2 r_max (1 + gap)
  int release_layers = 3;         ///< lattice layers at the bottom of the funnel that grains are released into
  double lift_stall_time_s = 0;   ///< the funnel is lifted when the pour made no progress for this long at the pile top
  double pour_stall_time_s = 0;   ///< no progress this long, pile below the outlet: an arch
  double funnel_lift_step_m = 0;  ///< how far the funnel is lifted each time the pile reaches the outlet
  SettleCriterion settle;
  double dt_s = 0;
  double skin_m = 0;
  double overlap_limit_fraction = 0.05;
  std::optional<double> critical_speed_m_s;
  std::uint64_t seed = 1;
};

/// One sample of the build's kinetic-energy history.
struct HistorySample {
  double time_s = 0;
  double kinetic_J = 0;  ///< translational + rotational
  double kinetic_translational_J = 0;
  double ledger_drift_J = 0;  ///< kinetic + springs + dissipated - external work, less what the rebuilds changed
  double dissipated_J = 0;
  double external_work_J = 0;
  int phase = 0;  ///< 0 pour (funnel in place), 1 funnel removed (settling)
};

/// The settled pile and the record of how it was built.
struct Sandpile {
  dem::Particles particles;  ///< free grains first (ids 0..N-1), then the fixed floor spheres
  /// The settled pile's pair contact history (tangential and rolling springs by stable ids:
  /// the pair_* fields), so a later run starts with its contacts loaded (seed_pair_history).
  dem::RestartState contacts;
  RoughFloor floor;
  std::vector<HistorySample> history;
  Funnel funnel;                 ///< where it was at its removal (lifted funnel_lifts times)
  std::string pour_end;          ///< how the pour ended (drained, or an arch held the last grains), the lifts
  std::size_t funnel_lifts = 0;  ///< times the funnel was lifted (the pile had reached the outlet)
  double pour_end_time_s = 0;
  std::size_t released_through_funnel = 0;  ///< grains released while the funnel was in place (all)
  double last_release_time_s = 0;           ///< the last grain was released (settling checks start here)
  std::size_t releases = 0;                 ///< scene rebuilds that released grains
  double settled_time_s = 0;
  std::int64_t steps = 0;
  double final_kinetic_per_grain_J = 0;
  /// Drift of kinetic + springs + dissipated - external work: sum of |drift| over the stretches between scene
  /// rebuilds (the ledger starts at zero; what remains is integration error).
  double energy_balance_error_J = 0;
  double energy_turnover_J = 0;        ///< kinetic + dissipated + |external work| at the end (the scale of the above)
  double funnel_removal_energy_J = 0;  ///< ledger change at the funnel's removal (spring energy of its contacts)
  double release_energy_J = 0;         ///< ledger change summed over the releases (0 unless a parked grain was hit)
  /// Ledger change summed over the lifts: spring energy of the dropped contacts between grains lifted with
  /// the funnel and the pile below.
  double funnel_lift_energy_J = 0;
};

/// Progress callback at every check: simulated time, phase ("pour", "settle"), kinetic energy per free grain.
using BuildProgress = std::function<void(double sim_time_s, const char* phase, double kinetic_per_grain_J)>;

/// Where a build stands between two checks, exactly: resuming from it continues the same build to a
/// bit-identical pile (tidepile-sandpile --resume).
struct BuildCheckpoint {
  int phase = 0;                                ///< 0 pour (funnel in place), 1 settling
  dem::RestartState state;                      ///< the engine's state
  std::vector<Vec3> release_sites_m;            ///< the funnel's release sites, lifted with it
  double outlet_height_m = 0;                   ///< the funnel's outlet after its lifts
  std::size_t next_parked = 0;                  ///< grains released so far (they are released in id order)
  double parking_base_m = 0;                    ///< lowest centre of a parked grain
  std::array<std::uint64_t, 4> jitter_state{};  ///< the release-site jitter's generator
  std::size_t in_funnel = 0;                    ///< grains in the funnel at the last check
  double last_progress_s = 0;                   ///< last release or change of in_funnel
  double below_since_s = -1;                    ///< settling: below the threshold since (−1: not)
  std::array<double, 3> ledger_J{};             ///< energy ledger: stretch start, drift, rebuilds
  Sandpile record;  ///< history and counters so far (its particles, contacts and floor are not used)
};

/// Checkpoints of a build: `write` is called between two checks once `interval_s` of wall time has
/// passed since the last one (0: never); `resume_from` continues a build from one.
struct BuildCheckpoints {
  double interval_s = 0;
  std::function<void(const BuildCheckpoint&)> write;
  const BuildCheckpoint* resume_from = nullptr;
};

/// Draws the grains (seeded), packs the floor, meters the grains into the funnel's release sites
/// (at rest, each site once it is clear), lifts the funnel whenever the pile has grown up to its outlet,
/// removes it once every grain is released and it has drained, and settles (docs/sandpile.md). Throws
/// NumericalError if the pile does not settle by settle.max_time_s, or if the pour stalls with the pile
/// below the outlet (an arch in the funnel) before every grain is released; after that, an arch's
/// contents slump when the funnel is removed.
Sandpile build_sandpile(const SandpileConfig& config, const BuildProgress& progress = {},
                        const BuildCheckpoints& checkpoints = {});

/// Radii of the free grains then of the floor, as build_sandpile draws them from the seed.
struct GrainDraw {
  std::vector<double> free_radii_m;
  RoughFloor floor;
};
GrainDraw draw_grains(const SandpileConfig& config);

/// Release sites: the lowest `layers` layers of a square lattice of spacing 2 r_max (1 + gap) in the
/// funnel, odd layers shifted by half a cell, from the outlet up, each site clear of the walls by
/// r_max (1 + gap); sets funnel.hopper_height_m (at least one spacing) to hold them.
std::vector<Vec3> release_sites(Funnel& funnel, double radius_max_m, double gap, int layers);

/// The funnel with hopper_height_m set as build_sandpile will set it (for the time-step analysis,
/// whose impact speed follows from the drop height of the highest grain).
Funnel filled_funnel(const SandpileConfig& config);

}  // namespace tidepile::granular
