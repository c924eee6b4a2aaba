#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tidepile/core/vec.hpp"
#include "tidepile/dem/force_terms.hpp"
#include "tidepile/dem/material.hpp"
#include "tidepile/dem/particles.hpp"
#include "tidepile/dem/thread_governor.hpp"
#include "tidepile/dem/walls.hpp"

namespace tidepile::dem {

/// Simulation box: x and y may be periodic over [lo, hi); z is always open.
struct Box {
  bool periodic_x = false;
  bool periodic_y = false;
  Vec3 lo_m = Vec3::Zero();
  Vec3 hi_m = Vec3::Zero();
};

/// Rolling-resistance model (SPEC §4), chosen per scene.
enum class RollingModel {
  constant_torque,        ///< SRM12 eq. 20 (the paper's): constant μ_r R*|F_N|, capped
  spring_dashpot_slider,  ///< Jiang 2015 / Zhang 2017: k_r = k_n (βR*)², C_r = C_n (βR*)², limit μ_r βR*|F_N|
  constant_torque_held,   ///< the SDS spring below SRM12's limit μ_r R*|F_N|: eq. 20 when rolling, held at rest
};

/// The stages' names of the rolling models, and what each does (one text for every stage's --help).
inline constexpr const char* rolling_model_names[] = {"srm12", "srm12_held", "sds"};
inline constexpr const char* rolling_model_help =
    "rolling friction (docs/physics.md): srm12, the paper's constant torque mu_r R* |F_N| (SRM12 eq. 20), which "
    "cannot hold a grain at rest and lets a pile creep at a speed proportional to dt; srm12_held, the same torque "
    "when rolling, held by a rolling spring below it (no creep); sds, spring-dashpot-slider with limit "
    "mu_r R*|F_N|/2 (Jiang et al. 2015)";
/// srm12, srm12_held or sds; InputError otherwise.
RollingModel rolling_model_from_name(const std::string& name);

/// Which compiled copy of the pair kernel runs (SimulationConfig::kernel_isa).
enum class KernelIsa {
  baseline,        ///< the build's own target (x86-64: SSE2), one contact at a time
  avx2,            ///< AVX2: frictional pairs four at a time, other models' rows in AVX2 encoding
  avx512,          ///< AVX-512: frictional pairs eight at a time
  best_available,  ///< the widest of these the CPU supports
};

struct SimulationConfig {
  double dt_s = 0;
  double skin_m = 0;  ///< Verlet skin; the list is rebuilt when a grain moved more than skin/2
  Box box;
  /// Stability guard: every guard_interval_steps steps, stop if a value is not finite or an
  /// overlap exceeds this fraction of the smaller radius (SPEC §4, pkdgrav warns at 3%).
  double overlap_limit_fraction = 0.05;
  int guard_interval_steps = 50;
  /// Critical-speed limiter (SPEC §3, paper §3.3); off when empty. See docs/physics.md for the rule.
  std::optional<double> critical_speed_m_s;
  RollingModel rolling_model = RollingModel::constant_torque;
  /// The tangential spring turns with its pair about the contact normal (TangentialSpringOf): for
  /// piles that spin as a whole (tidepile-reshape). Off, the spring is only kept in the tangent
  /// plane (LAMMPS), as every run before it. The rolling springs (srm12_held, sds) do not turn.
  bool tangential_spring_turns = false;
  /// Instruction set of the pair kernel: the same arithmetic in the same order either way, so the
  /// results are bit-identical; a set the CPU lacks falls back to the widest it has below
  /// (docs/BENCHMARKS.md).
  KernelIsa kernel_isa = KernelIsa::best_available;
  /// The SIMD lanes' scan of the list runs without a branch on the touching test when a thread has
  /// more listed pairs than this per step: the branch's outcomes repeat from step to step, and a
  /// core predicts them for a few thousand pairs but not for tens of thousands (docs/BENCHMARKS.md:
  /// pile2000, 6800 pairs, runs 5 % slower branch-free, bed20000, 68 000, 12 % faster).
  /// Bit-identical either way.
  std::size_t branch_free_scan_min_pairs = 16384;
  /// The pair pass, the wall contacts and the kicks after them in one parallel region
  /// (docs/BENCHMARKS.md: 0.96 of the local stage's time on 2 threads). Bit-identical either way;
  /// false only to compare the two.
  bool merged_region = true;
  /// The team for each chunk of steps is chosen from the chunks' wall times: the full team where
  /// it is faster, one thread where the cores are shared and waits for a descheduled team mate
  /// make it slower (ThreadGovernor). Bit-identical either way; false for a fixed team (benchmarks).
  bool adaptive_threads = true;
};

/// Energy bookkeeping (J). balance() = kinetic + potential + dissipated − external_work is
/// constant up to the integration error (docs/physics.md states the tolerance).
struct Energies {
  double kinetic_translational_J = 0;
  double kinetic_rotational_J = 0;
  double spring_normal_J = 0;      ///< Σ ½ k_n x²
  double spring_tangential_J = 0;  ///< Σ ½ k_t |S|²
  double spring_rolling_J = 0;     ///< Σ ½ k_r |θ|² (spring–dashpot–slider rolling model only)
  double dissipated_J = 0;         ///< damping + sliding, rolling and twisting friction, since the start
  double external_work_J = 0;      ///< work done by the force terms since the start
  [[nodiscard]] double kinetic() const { return kinetic_translational_J + kinetic_rotational_J; }
  [[nodiscard]] double balance() const {
    return kinetic() + spring_normal_J + spring_tangential_J + spring_rolling_J + dissipated_J - external_work_J;
  }
};

/// Everything an exact restart needs, as plain arrays in the engine's particle order (ids given so
/// a reader can check it). Contact history: one row per pair (or particle–wall) contact.
struct RestartState {
  std::int64_t step = 0;
  std::vector<std::int64_t> id;
  MatN3 position_m, velocity_m_s, spin_rad_s;
  MatN3 contact_force_N, torque_Nm, external_force_N;  ///< forces of the last evaluation (first half-kick)
  MatN3 friction_torque_Nm;                            ///< its rolling + twisting part (0 rows when the model has none)
  VecX dissipated_J, external_work_J;                  ///< per-particle energy ledgers
  std::vector<std::int64_t> pair_id_p, pair_id_q;      ///< pair contacts with history (stable ids)
  MatN3 pair_tangential_spring_m;
  MatN3 pair_rolling_spring_rad;
  std::vector<std::int64_t> wall_index, wall_particle_id;  ///< wall contacts: global wall index, particle
  MatN3 wall_tangential_spring_m;
  MatN3 wall_rolling_spring_rad;
};

/// Statistics of the neighbour search, for benchmarks and tests.
struct NeighbourStats {
  std::int64_t rebuilds = 0;
  std::size_t pairs_in_list = 0;
  std::size_t pair_contacts = 0;  ///< pairs overlapping at the last force evaluation
  std::size_t wall_contacts = 0;
};

namespace detail {
struct EngineState;
class ContactPass;
}  // namespace detail

/// A DEM scene and its integrator: particles + materials + walls + force terms.
/// Build it, add walls and force terms, then call step(). The contact-model variant
/// (tangential / rolling / twisting parts) is chosen at the first step from the friction
/// coefficients of the materials actually used.
class Simulation {
 public:
  Simulation(Particles particles, std::vector<Material> materials, SimulationConfig config);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void add_wall(const PlaneWall& wall);
  void add_wall(const DiskWall& wall);
  void add_wall(const CylinderWall& wall);
  void add_wall(const ConeWall& wall);
  void add_force_term(std::unique_ptr<ForceTerm> term);

  /// Advances `steps` kick–drift–kick steps. Throws NumericalError from the stability guard.
  void step(std::int64_t steps = 1);
  /// Between steps: multiplies every moving grain's velocity and spin by `factor` (0 to 1) and
  /// books the kinetic energy taken as dissipated. A global viscous damping, applied by the caller
  /// as a pass of its own (the local stage's quiet start), so a run that never calls it steps
  /// exactly as it did. Starts the engine if it has not stepped yet. `only` (per particle, when
  /// not empty): the grains it damps, the others keep their motion (quiescence's settle after a
  /// wake damps the grains that stood still). `kept_spin` (per particle, when not empty): the part of
  /// each spin left as it is (a free spin, which no contact feels: free_spins in grain_sleep.hpp).
  void damp_motion(double factor, const std::vector<std::uint8_t>& only = {}, const std::vector<Vec3>& kept_spin = {});
  /// Between steps: damps each moving particle's motion relative to a given one,
  /// v ← v_ref + factor (v − v_ref) and ω ← ω_ref + factor (ω − ω_ref) (a self-gravitating pile's
  /// rigid rotation: tidepile-reshape's damped settling), booking the kinetic energy each loses as
  /// dissipated. damp_motion keeps a ledger formula of its own that the local stage's bits rest on.
  void damp_motion_about(double factor, const std::vector<Vec3>& velocity_ref_m_s,
                         const std::vector<Vec3>& spin_ref_rad_s);
  /// Whole-scene quiescence: advances the clock by `steps` without integrating. The scene stands
  /// still through them (velocities and spins are zeroed first, their kinetic energy booked as
  /// dissipated), and its forces are evaluated afresh at the new time. Its caller
  /// decides when a scene is quiet enough to sleep (the local stage's quiescence, docs/local.md).
  /// `kept_spin` (per particle, when not empty): the spins it keeps instead, as damp_motion.
  void sleep_steps(std::int64_t steps, const std::vector<Vec3>& kept_spin = {});
  /// Evaluates every force afresh at the current time and state (springs not advanced, nothing
  /// booked), the predicted velocities being the current ones: after a caller replaced part of the
  /// state (the local stage's grain quiescence merges a sub-scene back), so no grain kicks with
  /// forces of a configuration it no longer has.
  void refresh_forces();

  [[nodiscard]] const Particles& particles() const { return particles_; }
  /// Mutable access (e.g. to set initial velocities) before the first step.
  Particles& particles_mut();
  [[nodiscard]] std::int64_t step_count() const;
  [[nodiscard]] double time_s() const;
  [[nodiscard]] const SimulationConfig& config() const { return config_; }
  [[nodiscard]] const std::vector<Material>& materials() const { return materials_; }
  [[nodiscard]] const WallSet& walls() const { return walls_; }
  [[nodiscard]] Energies energies() const;
  /// The kinetic parts of energies() alone: a pass over the grains, not over the contacts.
  [[nodiscard]] Energies kinetic_energies() const;
  [[nodiscard]] NeighbourStats neighbour_stats() const;
  /// The compiled contact-model variant in use, e.g. "tangential=spring rolling=srm12 twisting=none".
  [[nodiscard]] std::string variant() const;
  /// The instruction set the pair kernel runs with: "baseline" or "avx2" ("not started" before the first step).
  [[nodiscard]] std::string kernel_isa() const;

  [[nodiscard]] RestartState export_state() const;
  /// Restores a state exported from the same scene (same particles in the same order; walls,
  /// materials and force terms added by the caller first). Throws InputError on a mismatch.
  void import_state(const RestartState& state);
  /// Before the first step: starts with the pair contact history (tangential and rolling springs,
  /// by stable ids: state.pair_*) of another run over the same grains, e.g. the build of a pile,
  /// so a settled pile is not cold-started with unloaded springs. Forces are evaluated afresh;
  /// throws InputError for a pair not within reach.
  void seed_pair_history(const RestartState& state);

 private:
  void start();  ///< builds the engine state and picks the contact pass (first step or import)
  void advance(double max_displacement2);  ///< list check, t_{n+1}, forces at t_{n+1}
  [[nodiscard]] std::int64_t merged_run(std::int64_t remaining) const;
  void require_not_started(const char* what) const;
  void run_steps(std::int64_t steps);  ///< step() on the current team
  Particles particles_;
  std::vector<Material> materials_;
  SimulationConfig config_;
  WallSet walls_;
  std::vector<std::unique_ptr<ForceTerm>> force_terms_;
  std::unique_ptr<detail::EngineState> state_;
  std::unique_ptr<detail::ContactPass> pass_;
  std::optional<ThreadGovernor> governor_;
};

/// Leapfrog stability limit of a linear spring of stiffness k on reduced mass μ: dt < 2 sqrt(μ/k).
double leapfrog_limit_s(double k_kg_s2, double reduced_mass_kg);

}  // namespace tidepile::dem
