#pragma once
// The flexible rubble pile (paper §3.1): soft-sphere constants at boulder scale, spin-up, settling
// in isolation under self-gravity, then the encounter with the planet's tide (docs/reshape.md).
#include <functional>
#include <vector>

#include "tidepile/core/vec.hpp"
#include "tidepile/dem/material.hpp"
#include "tidepile/dem/particles.hpp"
#include "tidepile/dem/simulation.hpp"
#include "tidepile/reshape/tide.hpp"

namespace tidepile::reshape {

/// The soft-sphere constants chosen for the boulders: the material's k_n and k_t (centimetre
/// grains) scaled by one factor so that the static overlap estimate (SRM12 eq. 5) under the pile's
/// own gravity equals the target; friction and restitution unchanged.
struct ContactChoice {
  dem::Material material;
  double stiffness_scale = 1;          ///< k_n/k_n(material) = k_t/k_t(material)
  double overlap_target = 0;           ///< of a radius
  double overlap_static_estimate = 0;  ///< with the scaled k_n (equals the target)
  double overlap_spin_estimate = 0;    ///< a sphere hitting at the equatorial spin speed ω a (SRM12 eq. 4)
  double surface_gravity_m_s2 = 0;     ///< G M / R_eq²
  double contact_duration_s = 0;
  double dt_s = 0;  ///< t_c / samples_per_contact
};

/// `equivalent_radius_m`: radius of the sphere of the body's volume (the pile height of SRM12 eq. 5,
/// with the surface gravity: an overestimate by 2 of the central pressure of a uniform sphere).
ContactChoice choose_contacts(const dem::Material& base, const dem::Particles& boulders, double equivalent_radius_m,
                              double semi_major_axis_m, double spin_rate_rad_s, double overlap_target,
                              double samples_per_contact, double g_m3_kg_s2);

/// Sets every sphere to the rigid rotation ω about the centre of mass: v = ω × (r − R), spin ω.
void spin_up(dem::Particles& boulders, const Vec3& omega_rad_s);

struct Sample {
  double time_s = 0;  ///< settling: simulation time; encounter: orbit time (0 at perigee)
  double planet_distance_m = 0;
  double shape_factor = 0;
  Vec3 principal_moments_kg_m2 = Vec3::Zero();
  Vec3 omega_rad_s = Vec3::Zero();               ///< simulation axes
  Vec3 angular_momentum_kg_m2_s = Vec3::Zero();  ///< simulation axes
  double kinetic_J = 0;
  double internal_kinetic_J = 0;  ///< relative to the pile's rigid motion (PileState)
  double energy_balance_J = 0;
  double max_overlap_fraction = 0;
};

/// Durations count from the call (settling may continue an earlier phase).
struct SettleConfig {
  double min_s = 0, max_s = 0, check_interval_s = 0;
  double tolerance = 0;   ///< steady when |Δσ|/σ between checks stays below this
  int steady_checks = 3;  ///< for this many consecutive checks
};

struct SettleResult {
  std::vector<Sample> samples;
  bool steady = false;
  double sigma_scatter = 0;  ///< (max − min)/mean of σ over the last steady_checks + 1 checks: Δσ/σ's noise floor
  double angular_momentum_drift_relative = 0;  ///< max |L(t) − L(0)|/|L(0)| (isolation: conservation check)
};

using ProgressFn = std::function<void(double)>;  ///< simulated seconds done in this phase

SettleResult settle(dem::Simulation& sim, const SettleConfig& config, const ProgressFn& progress = {});

/// Settling to rest in the pile's own rotating frame: the motion relative to the pile's rigid
/// rotation (PileState::internal_kinetic_J) is damped, v ← v_rigid + e^(−Δt/τ)(v − v_rigid) after
/// every `damping_steps` steps (L and the centre of mass kept), until it falls below
/// `energy_ratio` of the rigid rotation's ½ L·ω; then the pile runs undamped, and it has settled
/// when the ratio stays below that level for `hold_s`. A check above it resumes the damping.
struct QuietConfig {
  double damping_time_s = 0;  ///< τ
  int damping_steps = 10;
  double energy_ratio = 0;  ///< internal / rigid-rotation kinetic energy
  double hold_s = 0, max_s = 0, check_interval_s = 0;
};

struct QuietResult {
  std::vector<Sample> samples;
  bool settled = false;
  double damped_s = 0;      ///< of the simulated time, with the damping on
  double held_s = 0;        ///< the last undamped stretch below the level
  double energy_ratio = 0;  ///< at the end
  double angular_momentum_drift_relative = 0;
};

QuietResult settle_quietly(dem::Simulation& sim, const QuietConfig& config, const ProgressFn& progress = {});

/// Internal kinetic energy over the rigid rotation's ½ L·ω (0 for a pile at rest in its rotating frame).
double internal_energy_ratio(const Sample& s);

struct EncounterConfig {
  double orbit_start_s = 0, orbit_end_s = 0;  ///< orbit times (0 at perigee)
  double sample_interval_s = 0;
  Mat3 sim_to_spc = Mat3::Identity();
  bool tide = true;  ///< false: the reference run without the planet (same duration, same samples)
};

struct EncounterResult {
  std::vector<Sample> samples;
  std::vector<Vec3> start_position_m;
};

/// Arms `tide` at the current simulation time (unless config.tide is false) and integrates to the orbit end.
EncounterResult encounter(dem::Simulation& sim, PlanetTide& tide, const EncounterConfig& config,
                          const ProgressFn& progress = {});

/// max_t |σ(t) − σ(0)|/σ(0) over the samples (paper Table 2's "maximum net change").
double max_relative_sigma_change(const std::vector<Sample>& samples);

/// Fluid Roche limit in planet radii, d = 2.44 R (ρ_P/ρ)^(1/3) (Roche 1849; paper Table 2's column).
double fluid_roche_limit_planet_radii(double planet_density_kg_m3, double bulk_density_kg_m3);

}  // namespace tidepile::reshape
