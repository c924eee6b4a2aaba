// Kick–drift–kick leapfrog, force evaluation, energy ledgers, stability guard and restart state.
#include "tidepile/dem/simulation.hpp"

#include <omp.h>
#include <strings.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <span>
#include <sstream>
#include <string_view>
#include <thread>
#include <unordered_map>

#include "contact_lanes.hpp"
#include "engine_state.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/machine.hpp"
#include "tidepile/dem/contact_params.hpp"
#include "tidepile/dem/timestep.hpp"

namespace tidepile::dem {

using detail::EngineState;

RollingModel rolling_model_from_name(const std::string& name) {
  if (name == "srm12") return RollingModel::constant_torque;
  if (name == "srm12_held") return RollingModel::constant_torque_held;
  if (name == "sds") return RollingModel::spring_dashpot_slider;
  throw InputError(InputProblem{"", "rolling_model", "'" + name + "'", "srm12, srm12_held or sds"});
}

double leapfrog_limit_s(double k_kg_s2, double reduced_mass_kg) {
  // a linear oscillator of angular frequency sqrt(k/μ) is stable under leapfrog for ω dt < 2
  return 2.0 * std::sqrt(reduced_mass_kg / k_kg_s2);
}

Simulation::Simulation(Particles particles, std::vector<Material> materials, SimulationConfig config)
    : particles_(std::move(particles)), materials_(std::move(materials)), config_(config) {
  if (particles_.size() == 0) throw InputError("a DEM scene needs at least one particle");
  if (!(config_.dt_s > 0)) throw InputError(InputProblem{"", "dt", std::to_string(config_.dt_s), "a time step > 0 s"});
  if (!(config_.skin_m >= 0)) throw InputError(InputProblem{"", "skin", std::to_string(config_.skin_m), ">= 0 m"});
  for (int m : particles_.material) {
    if (m < 0 || static_cast<std::size_t>(m) >= materials_.size()) {
      throw InputError(InputProblem{"", "particle material", std::to_string(m),
                                    "an index below " + std::to_string(materials_.size())});
    }
  }
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (particles_.fixed[i]) {
      particles_.velocity_m_s[i].setZero();
      particles_.spin_rad_s[i].setZero();
    }
  }
}

Simulation::~Simulation() = default;

void Simulation::require_not_started(const char* what) const {
  if (state_) throw Error(ExitCode::internal, std::string(what) + " must be set before the first step");
}

void Simulation::add_wall(const PlaneWall& wall) { require_not_started("walls"), walls_.add(wall); }
void Simulation::add_wall(const DiskWall& wall) { require_not_started("walls"), walls_.add(wall); }
void Simulation::add_wall(const CylinderWall& wall) { require_not_started("walls"), walls_.add(wall); }
void Simulation::add_wall(const ConeWall& wall) { require_not_started("walls"), walls_.add(wall); }
void Simulation::add_force_term(std::unique_ptr<ForceTerm> term) {
  require_not_started("force terms");
  force_terms_.push_back(std::move(term));
}

Particles& Simulation::particles_mut() {
  require_not_started("particle state");
  return particles_;
}

std::int64_t Simulation::step_count() const { return state_ ? state_->step : 0; }
double Simulation::time_s() const { return static_cast<double>(step_count()) * config_.dt_s; }
std::string Simulation::variant() const { return pass_ ? pass_->variant() : "not started"; }
std::string Simulation::kernel_isa() const {
  if (!state_) return "not started";
  return pass_->row_copy_name(*state_);
}
NeighbourStats Simulation::neighbour_stats() const { return state_ ? state_->stats : NeighbourStats{}; }

namespace {
/// Whether every material pair that can touch, a moving grain's material with any present one, has
/// a friction part (EngineState::every_pair_frictional).
bool every_pair_frictional(const detail::EngineState& s) {
  std::vector<char> present(static_cast<std::size_t>(s.material_count), 0), moving(present);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const auto m = static_cast<std::size_t>(s.particles.material[i]);
    present[m] = 1;
    if (!s.particles.fixed[i]) moving[m] = 1;
  }
  for (int a = 0; a < s.material_count; ++a)
    for (int b = 0; b < s.material_count; ++b)
      if (moving[static_cast<std::size_t>(a)] && present[static_cast<std::size_t>(b)] &&
          s.material(a, b).frictionless())
        return false;
  return true;
}

/// Calls visit(i, j, list entry k, overlap) for every pair of the Verlet list (overlap may be ≤ 0).
template <class State, class Visit>
void for_each_listed_pair(const State& s, Visit&& visit) {
  const auto& list = s.pairs;
  const auto& p = s.particles;
  for (std::size_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (auto k = static_cast<std::size_t>(list.row_start[i]); k < static_cast<std::size_t>(list.row_start[i + 1]);
         ++k) {
      const auto j = static_cast<std::size_t>(list.partner[k]);
      visit(i, j, k, p.radius_m[i] + p.radius_m[j] - s.separation(i, j).norm());
    }
}

/// Calls visit(wall, wall index, list entry k, particle i) for every wall-contact candidate of the
/// list, walls in their global order (the types of the tuple in turn).
template <class List, class Walls, class Visit>
void for_each_wall_candidate(const List& list, const Walls& walls, Visit&& visit) {
  std::size_t wall_index = 0;
  std::apply(
      [&](const auto&... per_type) {
        (..., [&] {
          for (const auto& wall : per_type) {
            const std::size_t w = wall_index++;
            for (auto k = static_cast<std::size_t>(list.wall_start[w]);
                 k < static_cast<std::size_t>(list.wall_start[w + 1]); ++k)
              visit(wall, w, k, static_cast<std::size_t>(list.particle[k]));
          }
        }());
      },
      walls);
}

/// Keeps positions inside [lo, hi) on periodic axes.
void wrap_position(const Box& box, Vec3& x) {
  const auto wrap = [](double& v, double lo, double hi) {
    if (v >= hi) {
      v -= hi - lo;
    } else if (v < lo) {
      v += hi - lo;
    }
  };
  if (box.periodic_x) wrap(x.x(), box.lo_m.x(), box.hi_m.x());
  if (box.periodic_y) wrap(x.y(), box.lo_m.y(), box.hi_m.y());
}

/// What the force terms see at step `step` for these moving grains.
ForceContext force_context(const EngineState& s, std::int64_t step, std::span<const int> grains) {
  return {static_cast<double>(step) * s.config.dt_s,
          step,
          s.particles.position_m,
          s.velocity_pred,
          s.particles.mass_kg,
          grains};
}

/// Adds force terms [first_term, end_term) for these moving grains.
void add_force_terms(EngineState& s, std::int64_t step, std::size_t first_term, std::size_t end_term,
                     std::span<const int> grains) {
  const ForceContext context = force_context(s, step, grains);
  for (std::size_t t = first_term; t < end_term; ++t)
    s.force_terms[t]->add_forces(context, std::span<Vec3>(s.external_force_N.data(), s.external_force_N.size()));
}

/// Forces at the current step from scratch (the first evaluation of a run): every force term, then
/// the contact pass.
void evaluate_forces(EngineState& s, const detail::ContactPass& pass, const detail::ForcePass& mode) {
  // the force arrays are zero: fresh, or cleared by the kick–drift that used them
  add_force_terms(s, s.step, 0, s.force_terms.size(), s.moving);
  pass.run(s, mode);
  s.forces_valid = true;
}

/// Rolling and twisting torques have no potential: the work the half-kick makes them do,
/// τ_f·(ω_before + ω_after)/2 · dt/2, is what they dissipate (exactly as applied).
inline void book_friction_torque_work(EngineState& s, std::size_t i, const Vec3& dw, double half_dt) {
  if (s.friction_torque_Nm.empty()) return;
  const Vec3& w = s.particles.spin_rad_s[i];
  s.dissipated_J[i] -= s.friction_torque_Nm[i].dot(w + 0.5 * dw) * half_dt;
}

/// The rows add reactions to fixed particles with a row of their own too (PairList::fixed_with_rows);
/// they are never used (a fixed particle does not move), and are cleared with the moving ones' so
/// they never accumulate.
void clear_fixed_accumulators(EngineState& s, std::size_t i) {
  s.contact_force_N[i].setZero();
  s.torque_Nm[i].setZero();
  if (!s.friction_torque_Nm.empty()) s.friction_torque_Nm[i].setZero();
}

/// One grain's half-kick increments: the same for the second half-kick of a step and the first
/// of the next (the forces do not change between them), so a fused pass computes them once.
struct HalfKick {
  Vec3 force;  ///< contact + external force on the grain
  Vec3 dv;     ///< F dt/(2m)
  Vec3 dw;     ///< τ dt/(2I)
};

template <bool external>
TIDEPILE_DEM_KERNEL HalfKick half_kick_of(const EngineState& s, std::size_t i, double half_dt) {
  const Particles& p = s.particles;
  Vec3 force = s.contact_force_N[i];
  if constexpr (external) force += s.external_force_N[i];
  return {force, force * (p.inv_mass_1_kg[i] * half_dt), s.torque_Nm[i] * (p.inv_inertia_1_kg_m2[i] * half_dt)};
}

/// First half-kick, drift and prediction of v and ω to t_{n+1} for grain i; returns its squared
/// displacement since the last list build. Books external work exactly as the kick applies it:
/// F·(v_before + v_after)/2 · dt/2.
template <bool external>
TIDEPILE_DEM_KERNEL double kick_drift_grain(EngineState& s, std::size_t i, const HalfKick& h, double half_dt,
                                            double dt) {
  Particles& p = s.particles;
  book_friction_torque_work(s, i, h.dw, half_dt);
  const Vec3 v_half = p.velocity_m_s[i] + h.dv;
  if constexpr (external) {
    s.external_work_J[i] += s.external_force_N[i].dot(p.velocity_m_s[i] + v_half) * (0.5 * half_dt);
  }
  p.velocity_m_s[i] = v_half;
  p.spin_rad_s[i] += h.dw;
  const Vec3 step = v_half * dt;
  p.position_m[i] += step;
  wrap_position(s.config.box, p.position_m[i]);
  s.displacement_m[i] += step;
  s.velocity_pred[i] = v_half + h.dv;
  s.spin_pred[i] = p.spin_rad_s[i] + h.dw;
  // used: clear for the next evaluation
  s.contact_force_N[i].setZero();
  s.torque_Nm[i].setZero();
  if (!s.friction_torque_Nm.empty()) s.friction_torque_Nm[i].setZero();
  if constexpr (external) s.external_force_N[i].setZero();
  return s.displacement_m[i].squaredNorm();
}

/// Critical-speed limiter (SPEC §3): a grain slower than v_c whose velocity opposes its
/// acceleration (it is decelerating) is stopped; likewise a spin below v_c/r opposing its torque.
/// Applied to each grain right after its second half-kick, with the force and torque that kick used.
inline void limit_critical_speed(EngineState& s, std::size_t i, const Vec3& force, double v_c) {
  Particles& p = s.particles;
  Vec3& v = p.velocity_m_s[i];
  if (v.squaredNorm() < v_c * v_c && v.dot(force) < 0) v.setZero();
  Vec3& w = p.spin_rad_s[i];
  const double w_c = v_c / p.radius_m[i];
  if (w.squaredNorm() < w_c * w_c && w.dot(s.torque_Nm[i]) < 0) w.setZero();
}

/// Second half-kick of grain i; with `limited`, the critical-speed limiter at v_c after it.
template <bool external, bool limited>
TIDEPILE_DEM_KERNEL void kick_grain(EngineState& s, std::size_t i, const HalfKick& h, double half_dt,
                                    [[maybe_unused]] double v_c) {
  Particles& p = s.particles;
  const Vec3 v_new = p.velocity_m_s[i] + h.dv;
  if constexpr (external) {
    s.external_work_J[i] += s.external_force_N[i].dot(p.velocity_m_s[i] + v_new) * (0.5 * half_dt);
  }
  p.velocity_m_s[i] = v_new;
  book_friction_torque_work(s, i, h.dw, half_dt);
  p.spin_rad_s[i] += h.dw;
  if constexpr (limited) limit_critical_speed(s, i, h.force, v_c);
}

/// The kick writes the state that the other threads' rows read for their boundary pairs, so those
/// cache lines are shared with another core when it stores to them; asking for them a few grains
/// ahead with intent to write overlaps the wait for their ownership (docs/BENCHMARKS.md: the second
/// thread's kick 0.165 s -> 0.12 s on pile2000).
inline constexpr std::size_t kick_prefetch_distance = 12;

inline void prefetch_kick_writes(const EngineState& s, int j) {
  const auto i = static_cast<std::size_t>(j);
  detail::prefetch_for_write(&s.particles.velocity_m_s[i]);
  detail::prefetch_for_write(&s.particles.spin_rad_s[i]);
  detail::prefetch_for_write(&s.particles.position_m[i]);
  detail::prefetch_for_write(&s.velocity_pred[i]);
  detail::prefetch_for_write(&s.spin_pred[i]);
}

/// The kicks of consecutive grains on SIMD lanes, for the instruction set of the pair rows
/// (kick_lanes.inc; bit-identical to the grain-by-grain kicks below).
#if TIDEPILE_DEM_HAS_LANES
using detail::KickSet;
template <bool external, bool limited, bool second, bool first>
KickSet kick_set_for(const EngineState& s) {
  return detail::lanes::kick_set_for<external, limited, second, first>(s.isa);
}
#else
using detail::KickSet;
template <bool, bool, bool, bool>
KickSet kick_set_for(const EngineState&) {
  return {};
}
#endif

/// Whether grains[ii], ..., grains[ii + width − 1] exist and are consecutive indices.
inline bool starts_consecutive(std::span<const int> grains, std::size_t ii, std::size_t width) {
  if (width < 2 || ii + width > grains.size()) return false;
  for (std::size_t l = 1; l < width; ++l)
    if (grains[ii + l] != grains[ii] + static_cast<int>(l)) return false;
  return true;
}

/// The kicks of `grains` (moving grain indices). `second` ends a step (second half-kick); `first`
/// begins one (first half-kick and drift), and returns the largest squared displacement since the
/// last list build. Both at once is the same arithmetic per grain as the two passes in turn, in one
/// sweep over the grains. `prefetch`: another core's rows read these grains.
template <bool external, bool limited, bool second, bool first>
double kick_grains(EngineState& s, std::span<const int> grains, bool prefetch, [[maybe_unused]] double v_c) {
  const double half_dt = 0.5 * s.config.dt_s;
  [[maybe_unused]] const double dt = s.config.dt_s;
  const KickSet lanes = kick_set_for<external, limited, second, first>(s);
  double max_displacement2 = 0;
  const std::size_t prefetch_end = prefetch ? grains.size() : 0;
  for (std::size_t ii = 0; ii < grains.size();) {
    const std::size_t n = starts_consecutive(grains, ii, lanes.width) ? lanes.width : 1;
    for (std::size_t jj = ii; jj < ii + n && jj + kick_prefetch_distance < prefetch_end; ++jj)
      prefetch_kick_writes(s, grains[jj + kick_prefetch_distance]);
    const auto i = static_cast<std::size_t>(grains[ii]);
    if (n > 1) {
      max_displacement2 = std::max(max_displacement2, lanes.kick(s, i, half_dt, dt, v_c));
    } else {
      const HalfKick h = half_kick_of<external>(s, i, half_dt);
      if constexpr (second) kick_grain<external, limited>(s, i, h, half_dt, v_c);
      if constexpr (first)
        max_displacement2 = std::max(max_displacement2, kick_drift_grain<external>(s, i, h, half_dt, dt));
    }
    ii += n;
  }
  return max_displacement2;
}

/// Before a share's first half-kick: the contact pass adds reactions to fixed particles too, and
/// each thread clears those of its own blocks, which its rows wrote, so that their cache lines stay
/// with its core.
void clear_fixed_of_share(EngineState& s, const detail::ThreadShare& share) {
  const std::vector<int>& fixed = s.pairs.fixed_with_rows;
  const auto [first_fixed, end_fixed] = detail::fixed_of_share(s.pairs, fixed, share);
  for (std::size_t k = first_fixed; k < end_fixed; ++k) clear_fixed_accumulators(s, static_cast<std::size_t>(fixed[k]));
}

/// After their first half-kick and drift: the per-grain terms of the next evaluation (next_step) on
/// the grains just drifted, whose data this core holds.
void add_grain_terms(EngineState& s, std::int64_t next_step, std::span<const int> grains) {
  add_force_terms(s, next_step, 0, s.grain_terms, grains);
}

std::span<const int> moving_of_share(const EngineState& s, const detail::ThreadShare& share) {
  return std::span<const int>(s.moving).subspan(share.first_moving, share.end_moving - share.first_moving);
}

/// The kick pass of one thread: the grains of its ThreadShare, the ones whose contacts it computes.
template <bool external, bool limited, bool second, bool first>
double kick_share(EngineState& s, const detail::ThreadShare& share, double v_c) {
  if constexpr (first) clear_fixed_of_share(s, share);
  // with one thread no other core holds the lines: the prefetch would only cost instructions
  const double max_displacement2 =
      kick_grains<external, limited, second, first>(s, moving_of_share(s, share), omp_get_num_threads() > 1, v_c);
  if constexpr (first && external) add_grain_terms(s, s.step + 1, moving_of_share(s, share));
  return max_displacement2;
}

/// kick_share in a parallel region of its own.
template <bool external, bool limited, bool second, bool first>
double kick_pass(EngineState& s, double v_c) {
  const int threads = detail::pass_threads(s.moving.size(), omp_get_max_threads());
  double max_displacement2 = 0;
#pragma omp parallel num_threads(threads) reduction(max : max_displacement2)
  {
    const detail::ThreadShare share = detail::thread_share(s.pairs, omp_get_thread_num(), omp_get_num_threads());
    max_displacement2 = kick_share<external, limited, second, first>(s, share, v_c);
  }
  return max_displacement2;
}

/// Spins of a wait before it starts yielding its core: a wait between two threads on cores of
/// their own lasts a few microseconds (well below this); with more threads than cores the awaited
/// thread may need this core to get on (without the yield, 4 threads on 2 cores took 35x the time
/// of 2, docs/BENCHMARKS.md).
inline constexpr int spins_before_yield = 2000;

/// Waits until `done()`: a spin loop (x86's PAUSE frees the core's resources for its sibling),
/// then yielding the core between checks.
template <class Done>
void wait_until(const Done& done) {
  for (int spins = 0; !done();) {
    if (spins == spins_before_yield) {
      std::this_thread::yield();
      continue;
    }
    ++spins;
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_ia32_pause();
#endif
  }
}

/// The merged region's kick order for this list build and team size.
void make_kick_order_for(EngineState& s, int threads) {
  if (s.kick_order.threads != threads || s.kick_order.list_build != s.stats.rebuilds)
    s.kick_order = detail::make_kick_order(s.pairs, s.wall_list, s.moving, threads, s.stats.rebuilds);
}

/// The merged region's kick order and hand-off flags, for `threads` threads.
void prepare_hand_off(EngineState& s, int threads) {
  make_kick_order_for(s, threads);
  // a new vector, moved in: its flags are made in place (an atomic neither copies nor moves)
  if (s.rows_done.size() < static_cast<std::size_t>(threads))
    s.rows_done = std::vector<detail::RowsDone>(static_cast<std::size_t>(threads));
}

/// Until every thread below `thread` has finished the rows of merged pass `token`.
void wait_for_lower_rows(const EngineState& s, int thread, std::int64_t token) {
  for (int u = 0; u < thread; ++u)
    wait_until(
        [&] { return s.rows_done[static_cast<std::size_t>(u)].passes.load(std::memory_order_acquire) >= token; });
}

/// What one thread's part of a merged step found.
struct MergedPart {
  double max_displacement2 = 0;
  std::size_t touching = 0, wall_touching = 0;
};

/// One thread's part of merged step `step`, its merged pass `token`: the pair pass, the wall
/// contacts and the kicks after them (ContactPass::rows_of_share, then the cross slots, the walls
/// and kick_grains). A thread's rows read only its own grains and, across its share's end, grains of
/// higher threads, and a lower thread's rows fill some of its cross slots: so each thread, its rows
/// done, raises its flag (RowsDone), finishes and kicks its grains that no lower thread reads
/// (KickOrder), then waits for the lower threads' flags and does the rest. Thread 0 never waits.
/// Each grain sums its rows, its cross slots and its walls (in their global order) as the separate
/// passes do: the same operations in the same order.
template <bool external, bool limited, bool second, bool first>
MergedPart merged_part(EngineState& s, const detail::ContactPass& pass, double v_c, std::int64_t token,
                       std::int64_t step) {
  const detail::ForcePass mode{s.config.dt_s, true};
  const int thread = omp_get_thread_num();
  const detail::ThreadShare share = detail::thread_share(s.pairs, thread, omp_get_num_threads());
  MergedPart part;
  part.touching = pass.rows_of_share(s, mode, share);
  s.rows_done[static_cast<std::size_t>(thread)].passes.store(token, std::memory_order_release);
  const auto [independent, dependent] = s.kick_order.of_share(share, thread);
  if constexpr (first) clear_fixed_of_share(s, share);
  pass.add_cross_slots(s, independent.grains);
  part.wall_touching += pass.add_wall_contacts(s, mode, independent.walls);
  part.max_displacement2 = kick_grains<external, limited, second, first>(s, independent.grains, false, v_c);
  if constexpr (first && external) add_grain_terms(s, step + 1, independent.grains);
  wait_for_lower_rows(s, thread, token);
  pass.add_cross_slots(s, dependent.grains);
  part.wall_touching += pass.add_wall_contacts(s, mode, dependent.walls);
  // the swap of ContactPass::run, share by share (no row reads the counts until the next step)
  if (!s.contacts_now.empty()) {
    const auto first_particle = static_cast<std::ptrdiff_t>(s.pairs.block_start[share.first_block]);
    const auto end_particle = static_cast<std::ptrdiff_t>(s.pairs.block_start[share.end_block]);
    std::copy(s.contacts_now.begin() + first_particle, s.contacts_now.begin() + end_particle,
              s.contacts_last.begin() + first_particle);
  }
  part.max_displacement2 = std::max(part.max_displacement2, kick_grains<external, limited, second, first>(
                                                                s, dependent.grains, omp_get_num_threads() > 1, v_c));
  if constexpr (first && external) add_grain_terms(s, step + 1, dependent.grains);
  return part;
}

/// A team smaller than asked for needs the kick order of its own size (inside the region).
void match_kick_order_to_team(EngineState& s) {
  if (omp_get_num_threads() != s.kick_order.threads) {
#pragma omp single
    make_kick_order_for(s, omp_get_num_threads());
  }
}

/// Before a merged region: the cross slots and the hand-off for the current list; returns the
/// threads to ask for.
int prepare_merged_region(EngineState& s, const detail::ContactPass& pass) {
  const int threads = detail::pass_threads(s.particles.size(), omp_get_max_threads());
  s.size_cross_slots(pass.has_friction_torque());
  prepare_hand_off(s, threads);
  return threads;
}

/// One merged step in a parallel region of its own: one join a step.
template <bool external, bool limited, bool second, bool first>
double forces_then_kicks(EngineState& s, const detail::ContactPass& pass, double v_c) {
  const int threads = prepare_merged_region(s, pass);
  const std::int64_t token = ++s.merged_passes;
  double max_displacement2 = 0;
  std::size_t touching = 0, wall_touching = 0;
#pragma omp parallel num_threads(threads) reduction(max : max_displacement2) reduction(+ : touching, wall_touching)
  {
    match_kick_order_to_team(s);
    const MergedPart part = merged_part<external, limited, second, first>(s, pass, v_c, token, s.step);
    max_displacement2 = part.max_displacement2;
    touching += part.touching;
    wall_touching += part.wall_touching;
  }
  s.stats.pair_contacts = touching;
  s.stats.wall_contacts = wall_touching;
  s.forces_valid = true;
  return max_displacement2;
}

/// One thread's arrivals at the merged steps' barrier, and what its last two steps found (a step's
/// results are read after the barrier that ends it, while a faster thread may already write the
/// next step's: two slots, by the step's parity). A cache line of its own.
struct alignas(64) StepsDone {
  std::atomic<std::int64_t> arrivals{0};
  MergedPart part[2];
};

/// The barrier of the merged steps' region: every thread of the team has arrived `count` times.
/// A wait on the others' lines (the runtime's fork and join cost more cache-line transfers).
void team_barrier(std::vector<StepsDone>& done, int team, std::size_t me, std::int64_t count) {
  done[me].arrivals.store(count, std::memory_order_release);
  for (std::size_t u = 0; u < static_cast<std::size_t>(team); ++u)
    wait_until([&] { return done[u].arrivals.load(std::memory_order_acquire) >= count; });
}

/// Whether the list must be rebuilt before a step: a grain moved more than half the skin.
bool list_outdated(const EngineState& s, double max_displacement2) {
  return 4.0 * max_displacement2 > s.config.skin_m * s.config.skin_m;
}

/// `steps` merged steps (each Simulation::advance, then forces_then_kicks) in one parallel region,
/// for a scene whose force terms are all per grain (advance then adds none): the same work per
/// thread and step, with the region's own barrier between steps instead of a fork and a join. Every
/// thread takes the same rebuild decision (the largest displacement, from every thread's slot);
/// thread 0 rebuilds while the others wait. Returns the last step's largest squared displacement.
template <bool external, bool limited>
double merged_steps(EngineState& s, const detail::ContactPass& pass, double v_c, std::int64_t steps,
                    double max_displacement2) {
  const int threads = prepare_merged_region(s, pass);
  const std::int64_t first_token = s.merged_passes, first_step = s.step;
  std::vector<StepsDone> done(static_cast<std::size_t>(threads));
  MergedPart last;
#pragma omp parallel num_threads(threads)
  {
    match_kick_order_to_team(s);
    const int team = omp_get_num_threads();
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    std::int64_t arrivals = 0;
    double d2 = max_displacement2;
    for (std::int64_t k = 0; k < steps; ++k) {
      if (list_outdated(s, d2)) {  // every thread's step is done: the barrier that ended it
        if (me == 0) {
          detail::rebuild_lists(s);
          s.size_cross_slots(pass.has_friction_torque());
          make_kick_order_for(s, team);
        }
        team_barrier(done, team, me, ++arrivals);
      }
      const auto slot = static_cast<std::size_t>(k % 2);
      done[me].part[slot] =
          merged_part<external, limited, true, true>(s, pass, v_c, first_token + k + 1, first_step + k + 1);
      team_barrier(done, team, me, ++arrivals);
      d2 = 0;
      for (std::size_t u = 0; u < static_cast<std::size_t>(team); ++u)
        d2 = std::max(d2, done[u].part[slot].max_displacement2);
    }
    if (me == 0) {
      const auto slot = static_cast<std::size_t>((steps - 1) % 2);
      last.max_displacement2 = d2;
      for (std::size_t u = 0; u < static_cast<std::size_t>(team); ++u) {
        last.touching += done[u].part[slot].touching;
        last.wall_touching += done[u].part[slot].wall_touching;
      }
    }
  }
  s.step = first_step + steps;
  s.merged_passes = first_token + steps;
  s.stats.pair_contacts = last.touching;
  s.stats.wall_contacts = last.wall_touching;
  s.forces_valid = true;
  return last.max_displacement2;
}

/// Whether forces_then_kicks applies to this scene now.
bool merged_region_applies(const EngineState& s) {
  return s.config.merged_region && detail::pass_threads(s.particles.size(), omp_get_max_threads()) ==
                                       detail::pass_threads(s.moving.size(), omp_get_max_threads());
}

/// f.template operator()<external, limited>(v_c) for this scene: with or without external forces,
/// with or without the limiter (v_c its speed, or 0). The kick passes' one runtime-to-template switch.
template <class F>
double with_kick_terms(const EngineState& s, const std::optional<double>& critical_speed_m_s, const F& f) {
  const bool external = !s.force_terms.empty();
  if (critical_speed_m_s) {
    return external ? f.template operator()<true, true>(*critical_speed_m_s)
                    : f.template operator()<false, true>(*critical_speed_m_s);
  }
  return external ? f.template operator()<true, false>(0.0) : f.template operator()<false, false>(0.0);
}

/// forces_then_kicks for this scene.
template <bool second, bool first>
double forces_then_kicks_for(EngineState& s, const detail::ContactPass& pass,
                             const std::optional<double>& critical_speed_m_s) {
  return with_kick_terms(s, critical_speed_m_s, [&]<bool external, bool limited>(double v_c) {
    return forces_then_kicks<external, limited, second, first>(s, pass, v_c);
  });
}

/// The kick pass for this scene.
template <bool second, bool first>
double kick_pass_for(EngineState& s, const std::optional<double>& critical_speed_m_s) {
  return with_kick_terms(s, critical_speed_m_s, [&]<bool external, bool limited>(double v_c) {
    return kick_pass<external, limited, second, first>(s, v_c);
  });
}

/// merged_steps for this scene.
double merged_steps_for(EngineState& s, const detail::ContactPass& pass,
                        const std::optional<double>& critical_speed_m_s, std::int64_t steps, double max_displacement2) {
  return with_kick_terms(s, critical_speed_m_s, [&]<bool external, bool limited>(double v_c) {
    return merged_steps<external, limited>(s, pass, v_c, steps, max_displacement2);
  });
}

/// Why a contact went wrong: a time step beyond what resolves it, or (the step resolving it) grains
/// meeting faster than k_n can hold within the overlap limit.
std::string likely_cause(const EngineState& s, double reduced_mass_kg, double k_n, double overlap_m = 0) {
  std::ostringstream m;
  const double t_c = contact_duration_s(k_n, reduced_mass_kg, 1.0);
  const double limit = leapfrog_limit_s(k_n, reduced_mass_kg);
  if (overlap_m > 0 && s.config.dt_s <= t_c / min_steps_per_contact && s.config.dt_s < 0.5 * limit) {
    // an elastic impact at normal speed v overlaps by v sqrt(μ/k_n) (SRM12 eq. 4)
    m << "likely cause: an impact faster than k_n holds within the limit, not the time step (t_c/dt = "
      << t_c / s.config.dt_s << "): an overlap of " << overlap_m << " m takes a normal speed of about "
      << overlap_m * std::sqrt(k_n / reduced_mass_kg) << " m/s at k_n = " << k_n
      << " kg/s^2; stiffen k_n (an overlap falls as 1/sqrt(k_n)) or raise the overlap limit";
    return m.str();
  }
  m << "likely cause: the time step is too large for k_n: dt = " << s.config.dt_s
    << " s, while this contact (k_n = " << k_n << " kg/s^2, reduced mass " << reduced_mass_kg
    << " kg) has t_c = " << t_c << " s and leapfrog limit 2 sqrt(mu/k_n) = " << limit
    << " s; use dt <= t_c/30 (tidepile-params)";
  return m.str();
}

/// Cheap periodic check: non-finite state or an overlap beyond the bound stops the run.
void guard(const EngineState& s) {
  const Particles& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.position_m[i].allFinite() || !p.velocity_m_s[i].allFinite() || !p.spin_rad_s[i].allFinite()) {
      std::ostringstream m;
      m << "DEM stability guard at step " << s.step << ": particle id " << p.id[i]
        << " has a non-finite position, velocity or spin; "
        << likely_cause(s, 0.5 * p.mass_kg[i], s.material(p.material[i], p.material[i]).k_n_kg_s2);
      throw NumericalError(m.str());
    }
  }
  double worst = 0;
  std::size_t worst_p = 0, worst_q = 0;
  for_each_listed_pair(s, [&](std::size_t i, std::size_t j, std::size_t, double overlap) {
    const double fraction = overlap / std::min(p.radius_m[i], p.radius_m[j]);
    if (fraction > worst) {
      worst = fraction;
      worst_p = i;
      worst_q = j;
    }
  });
  std::size_t worst_wall = 0;
  for_each_wall_candidate(s.wall_list, s.walls.walls, [&](const auto& wall, std::size_t w, std::size_t, std::size_t i) {
    const double fraction = 1.0 - (wall.closest_point(p.position_m[i]) - p.position_m[i]).norm() / p.radius_m[i];
    if (fraction > worst) {
      worst = fraction;
      worst_p = worst_q = i;
      worst_wall = w;
    }
  });
  if (worst > s.config.overlap_limit_fraction && worst_p == worst_q) {
    std::ostringstream m;
    m << "DEM stability guard at step " << s.step << ": particle id " << p.id[worst_p] << " overlaps wall "
      << worst_wall << " by " << 100 * worst << "% of its radius (limit " << 100 * s.config.overlap_limit_fraction
      << "%); "
      << likely_cause(s, p.mass_kg[worst_p], s.material(p.material[worst_p], p.material[worst_p]).k_n_kg_s2,
                      worst * p.radius_m[worst_p]);
    throw NumericalError(m.str());
  }
  if (worst > s.config.overlap_limit_fraction) {
    std::ostringstream m;
    m << "DEM stability guard at step " << s.step << ": particles id " << p.id[worst_p] << " and id " << p.id[worst_q]
      << " overlap by " << 100 * worst << "% of the smaller radius (limit " << 100 * s.config.overlap_limit_fraction
      << "%); "
      << likely_cause(s, 1.0 / (p.inv_mass_1_kg[worst_p] + p.inv_mass_1_kg[worst_q]),
                      s.material(p.material[worst_p], p.material[worst_q]).k_n_kg_s2,
                      worst * std::min(p.radius_m[worst_p], p.radius_m[worst_q]));
    throw NumericalError(m.str());
  }
}

/// Each grain's touching contacts at the current positions, by the contact pass's own test: what
/// the last evaluation saw, so a fresh start and a restart give the caps the same shares.
void count_contacts(EngineState& s) {
  const Particles& p = s.particles;
  std::fill(s.contacts_last.begin(), s.contacts_last.end(), 0);
  for (std::size_t i = 0; i + 1 < s.pairs.row_start.size(); ++i) {
    for (auto k = static_cast<std::size_t>(s.pairs.row_start[i]);
         k < static_cast<std::size_t>(s.pairs.row_start[i + 1]); ++k) {
      const auto j = static_cast<std::size_t>(s.pairs.partner[k]);
      const double reach = p.radius_m[i] + p.radius_m[j];
      if (s.separation(i, j).squaredNorm() >= reach * reach) continue;
      ++s.contacts_last[i];
      ++s.contacts_last[j];
    }
  }
  for_each_wall_candidate(s.wall_list, s.walls.walls, [&](const auto& wall, std::size_t, std::size_t, std::size_t i) {
    if ((wall.closest_point(p.position_m[i]) - p.position_m[i]).squaredNorm() < p.radius_m[i] * p.radius_m[i])
      ++s.contacts_last[i];
  });
}

}  // namespace

void Simulation::start() {
  if (state_) return;
  auto s = std::make_unique<EngineState>(particles_, walls_, force_terms_, config_);
  const std::size_t n = particles_.size();
  s->material_count = static_cast<int>(materials_.size());
  for (const Material& a : materials_) {
    for (const Material& b : materials_) s->pair_materials.push_back(mix_materials(a, b));
  }
  for (auto* v : {&s->contact_force_N, &s->torque_Nm, &s->external_force_N, &s->velocity_pred, &s->spin_pred,
                  &s->displacement_m}) {
    v->assign(n, Vec3::Zero());
  }
  s->dissipated_J.assign(n, 0.0);
  s->external_work_J.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) (particles_.fixed[i] ? s->fixed : s->moving).push_back(static_cast<int>(i));
  s->velocity_pred = particles_.velocity_m_s;
  s->spin_pred = particles_.spin_rad_s;
  for (Vec3& x : particles_.position_m) wrap_position(config_.box, x);
  pass_ = detail::make_contact_pass(s->pair_materials, config_.rolling_model, config_.tangential_spring_turns);
  s->isa = detail::resolve_kernel_isa(config_.kernel_isa);
  s->every_pair_frictional = every_pair_frictional(*s);
  while (s->grain_terms < force_terms_.size() && force_terms_[s->grain_terms]->per_grain()) ++s->grain_terms;
  if (pass_->has_friction_torque()) {
    s->friction_torque_Nm.assign(n, Vec3::Zero());
    s->contacts_last.assign(n, 0);
    s->contacts_now.assign(n, 0);
  }
  state_ = std::move(s);
  detail::rebuild_lists(*state_);
  if (pass_->has_friction_torque()) count_contacts(*state_);
}

void Simulation::advance(double max_displacement2) {
  EngineState& s = *state_;
  if (list_outdated(s, max_displacement2)) detail::rebuild_lists(s);
  ++s.step;
  add_force_terms(s, s.step, s.grain_terms, s.force_terms.size(), s.moving);
}

/// How many of the next steps (of `remaining` in this call) run in one merged_steps region: those
/// before the call's last step and before the next guard step, where the merged region applies
/// and advance() adds no force term (every term is per grain); 0 where it does not apply.
std::int64_t Simulation::merged_run(std::int64_t remaining) const {
  const EngineState& s = *state_;
  if (!merged_region_applies(s) || s.grain_terms != s.force_terms.size()) return 0;
  std::int64_t run = remaining - 1;
  if (config_.guard_interval_steps > 0) {
    const std::int64_t interval = config_.guard_interval_steps;
    const std::int64_t next_guard = (s.step / interval + 1) * interval;
    run = std::min(run, next_guard - s.step - 1);
  }
  return run;
}

namespace {

/// Whether OpenMP's waiting threads spin (its default) rather than sleep: OMP_WAIT_POLICY=passive
/// or GOMP_SPINCOUNT=0 make them sleep.
bool waits_spin() {
  const char* policy = std::getenv("OMP_WAIT_POLICY");  // its values are case-insensitive
  if (policy != nullptr && ::strcasecmp(policy, "passive") == 0) return false;
  const char* spins = std::getenv("GOMP_SPINCOUNT");
  return spins == nullptr || std::string_view(spins) != "0";
}

/// The CPU time the threads of a team of `team` have used, each read by the thread itself: exact
/// (the process's clock counts the other threads' time only at the scheduler's ticks, too coarse
/// for a chunk of 20 ms). A team of 1 reads the calling thread's.
double team_cpu_s(int team) {
  const auto own_cpu_s = [] {
    timespec t{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  if (team == 1) return own_cpu_s();
  double sum = 0;
#pragma omp parallel num_threads(team) reduction(+ : sum)
  sum += own_cpu_s();
  return sum;
}

}  // namespace

/// Between two steps that are neither the last nor a guard step, the second half-kick of the one
/// and the first half-kick and drift of the next run as one pass (the same operations per grain).
void Simulation::step(std::int64_t steps) {
  const int full_team = omp_get_max_threads();
  if (!config_.adaptive_threads || full_team <= 1 || steps <= 1) return run_steps(steps);
  if (!governor_) governor_.emplace(full_team, waits_spin());
  for (std::int64_t done = 0; done < steps;) {
    const ThreadGovernor::Chunk chunk = governor_->next(steps - done);
    omp_set_num_threads(chunk.team);
    if (chunk.untimed_steps > 0) run_steps(chunk.untimed_steps);
    const auto started = std::chrono::steady_clock::now();
    const double cpu_started_s = team_cpu_s(chunk.team);
    const auto idle_started_s = chunk.team == 1 ? idle_cpu_seconds() : std::nullopt;
    run_steps(chunk.steps);
    const double cpu_s = team_cpu_s(chunk.team) - cpu_started_s;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const auto idle_s = idle_started_s ? idle_cpu_seconds() : std::nullopt;
    governor_->record(chunk, wall_s, cpu_s, idle_s ? (*idle_s - *idle_started_s) / wall_s : NAN);
    done += chunk.untimed_steps + chunk.steps;
  }
  omp_set_num_threads(full_team);
}

void Simulation::run_steps(std::int64_t steps) {
  start();
  EngineState& s = *state_;
  if (!s.forces_valid) {
    evaluate_forces(s, *pass_, {0.0, false});
    guard(s);
  }
  if (steps <= 0) return;
  double max_displacement2 = kick_pass_for<false, true>(s, config_.critical_speed_m_s);
  for (std::int64_t k = 0; k < steps; ++k) {
    const std::int64_t run = merged_run(steps - k);
    if (run > 1) {
      max_displacement2 = merged_steps_for(s, *pass_, config_.critical_speed_m_s, run, max_displacement2);
      k += run - 1;
      continue;
    }
    advance(max_displacement2);
    const bool last = k + 1 == steps;
    const bool guard_due = config_.guard_interval_steps > 0 && s.step % config_.guard_interval_steps == 0;
    const bool merged = merged_region_applies(s);
    if (!merged) {
      pass_->run(s, {config_.dt_s, true});
      s.forces_valid = true;
    }
    if (!last && !guard_due) {
      max_displacement2 = merged ? forces_then_kicks_for<true, true>(s, *pass_, config_.critical_speed_m_s)
                                 : kick_pass_for<true, true>(s, config_.critical_speed_m_s);
      continue;
    }
    if (merged) {
      forces_then_kicks_for<true, false>(s, *pass_, config_.critical_speed_m_s);
    } else {
      kick_pass_for<true, false>(s, config_.critical_speed_m_s);
    }
    if (guard_due) guard(s);
    if (!last) max_displacement2 = kick_pass_for<false, true>(s, config_.critical_speed_m_s);
  }
}

void Simulation::damp_motion(double factor, const std::vector<std::uint8_t>& only, const std::vector<Vec3>& kept_spin) {
  if (!(factor >= 0 && factor <= 1)) throw Error(ExitCode::internal, "damp_motion: a factor outside [0, 1]");
  for (const std::size_t size : {only.size(), kept_spin.size()})
    if (size != 0 && size != particles_.size())
      throw Error(ExitCode::internal, "damp_motion: a mask or spins of another scene's size");
  if (!state_) start();
  EngineState& s = *state_;
  Particles& p = particles_;
  const double kept = factor * factor;
  for (const int k : s.moving) {
    const auto i = static_cast<std::size_t>(k);
    if (!only.empty() && !only[i]) continue;
    const Vec3 keep = kept_spin.empty() ? Vec3::Zero() : kept_spin[i];
    const Vec3 felt_spin = p.spin_rad_s[i] - keep;  // ω − (+0) is ω to the bit, a zero's sign included
    const double kinetic_J =
        0.5 * (p.mass_kg[i] * p.velocity_m_s[i].squaredNorm() + p.inertia_kg_m2[i] * felt_spin.squaredNorm());
    p.velocity_m_s[i] *= factor;
    // without kept spins the product alone, as before them: +0 + (−0) would turn a zero's sign
    p.spin_rad_s[i] = kept_spin.empty() ? Vec3(factor * felt_spin) : Vec3(keep + factor * felt_spin);
    s.dissipated_J[i] += (1 - kept) * kinetic_J;
  }
}

void Simulation::damp_motion_about(double factor, const std::vector<Vec3>& velocity_ref_m_s,
                                   const std::vector<Vec3>& spin_ref_rad_s) {
  if (!(factor >= 0 && factor <= 1)) throw Error(ExitCode::internal, "damp_motion_about: a factor outside [0, 1]");
  if (velocity_ref_m_s.size() != particles_.size() || spin_ref_rad_s.size() != particles_.size())
    throw Error(ExitCode::internal, "damp_motion_about: reference motions of another scene's size");
  if (!state_) start();
  EngineState& s = *state_;
  Particles& p = particles_;
  const auto kinetic_J = [&](std::size_t i) {
    return 0.5 * (p.mass_kg[i] * p.velocity_m_s[i].squaredNorm() + p.inertia_kg_m2[i] * p.spin_rad_s[i].squaredNorm());
  };
  for (const int k : s.moving) {
    const auto i = static_cast<std::size_t>(k);
    const double before_J = kinetic_J(i);
    p.velocity_m_s[i] = velocity_ref_m_s[i] + factor * (p.velocity_m_s[i] - velocity_ref_m_s[i]);
    p.spin_rad_s[i] = spin_ref_rad_s[i] + factor * (p.spin_rad_s[i] - spin_ref_rad_s[i]);
    s.dissipated_J[i] += before_J - kinetic_J(i);
  }
}

void Simulation::sleep_steps(std::int64_t steps, const std::vector<Vec3>& kept_spin) {
  damp_motion(0.0, {}, kept_spin);
  state_->step += steps;
  // The forces at the new time now, not at the next step: a checkpoint taken while asleep then
  // holds the forces its resume will use (RestartState carries forces, not whether they are stale).
  refresh_forces();
}

void Simulation::refresh_forces() {
  start();
  EngineState& s = *state_;
  for (auto* zeroed : {&s.contact_force_N, &s.torque_Nm, &s.external_force_N, &s.friction_torque_Nm})
    std::fill(zeroed->begin(), zeroed->end(), Vec3::Zero());
  // the dashpots read the predicted velocities: those a resumed import starts from
  s.velocity_pred = particles_.velocity_m_s;
  s.spin_pred = particles_.spin_rad_s;
  evaluate_forces(s, *pass_, {0.0, false});
  guard(s);
}

Energies Simulation::kinetic_energies() const {
  Energies e;
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    e.kinetic_translational_J += 0.5 * p.mass_kg[i] * p.velocity_m_s[i].squaredNorm();
    e.kinetic_rotational_J += 0.5 * p.inertia_kg_m2[i] * p.spin_rad_s[i].squaredNorm();
  }
  return e;
}

Energies Simulation::energies() const {
  Energies e = kinetic_energies();
  const Particles& p = particles_;
  if (!state_) return e;
  const EngineState& s = *state_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e.dissipated_J += s.dissipated_J[i];
    e.external_work_J += s.external_work_J[i];
  }
  const auto& list = s.pairs;
  for_each_listed_pair(s, [&](std::size_t i, std::size_t j, std::size_t k, double overlap) {
    if (overlap <= 0) return;
    const PairMaterial& m = s.material(p.material[i], p.material[j]);
    e.spring_normal_J += 0.5 * m.k_n_kg_s2 * overlap * overlap;
    e.spring_tangential_J += 0.5 * m.k_t_kg_s2 * list.spring_m[k].squaredNorm();
    e.spring_rolling_J += 0.5 * RollingSpringDashpotSlider::stiffness(m.k_n_kg_s2, list.reduced_radius_m[k]) *
                          list.rolling_rad[k].squaredNorm();
  });
  for_each_wall_candidate(s.wall_list, walls_.walls, [&](const auto& wall, std::size_t, std::size_t k, std::size_t i) {
    const double overlap = p.radius_m[i] - (wall.closest_point(p.position_m[i]) - p.position_m[i]).norm();
    if (overlap <= 0) return;
    const PairMaterial& m = s.material(p.material[i], wall.material);
    e.spring_normal_J += 0.5 * m.k_n_kg_s2 * overlap * overlap;
    e.spring_tangential_J += 0.5 * m.k_t_kg_s2 * s.wall_list.spring_m[k].squaredNorm();
    e.spring_rolling_J += 0.5 * RollingSpringDashpotSlider::stiffness(m.k_n_kg_s2, p.radius_m[i]) *
                          s.wall_list.rolling_rad[k].squaredNorm();
  });
  return e;
}

namespace {
MatN3 rows_of(const std::vector<Vec3>& v) {
  MatN3 m(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return m;
}
void copy_rows(const MatN3& m, std::vector<Vec3>& v, const char* what) {
  if (static_cast<std::size_t>(m.rows()) != v.size()) {
    throw InputError(InputProblem{"", std::string("restart.") + what, std::to_string(m.rows()) + " rows",
                                  std::to_string(v.size()) + " rows"});
  }
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = m.row(static_cast<Eigen::Index>(i)).transpose();
}
}  // namespace

RestartState Simulation::export_state() const {
  RestartState r;
  const Particles& p = particles_;
  r.step = step_count();
  r.id = p.id;
  r.position_m = rows_of(p.position_m);
  r.velocity_m_s = rows_of(p.velocity_m_s);
  r.spin_rad_s = rows_of(p.spin_rad_s);
  if (!state_) return r;
  const EngineState& s = *state_;
  r.contact_force_N = rows_of(s.contact_force_N);
  r.torque_Nm = rows_of(s.torque_Nm);
  r.external_force_N = rows_of(s.external_force_N);
  r.friction_torque_Nm = rows_of(s.friction_torque_Nm);
  r.dissipated_J = Eigen::Map<const VecX>(s.dissipated_J.data(), static_cast<Eigen::Index>(p.size()));
  r.external_work_J = Eigen::Map<const VecX>(s.external_work_J.data(), static_cast<Eigen::Index>(p.size()));
  std::vector<Vec3> springs, rolling;
  for (std::size_t i = 0; i + 1 < s.pairs.row_start.size(); ++i) {
    for (auto k = static_cast<std::size_t>(s.pairs.row_start[i]);
         k < static_cast<std::size_t>(s.pairs.row_start[i + 1]); ++k) {
      if (s.pairs.spring_m[k].isZero(0) && s.pairs.rolling_rad[k].isZero(0)) continue;
      r.pair_id_p.push_back(p.id[i]);
      r.pair_id_q.push_back(p.id[static_cast<std::size_t>(s.pairs.partner[k])]);
      springs.push_back(s.pairs.spring_m[k]);
      rolling.push_back(s.pairs.rolling_rad[k]);
    }
  }
  r.pair_tangential_spring_m = rows_of(springs);
  r.pair_rolling_spring_rad = rows_of(rolling);
  springs.clear();
  rolling.clear();
  for (std::size_t w = 0; w + 1 < s.wall_list.wall_start.size(); ++w) {
    for (auto k = static_cast<std::size_t>(s.wall_list.wall_start[w]);
         k < static_cast<std::size_t>(s.wall_list.wall_start[w + 1]); ++k) {
      if (s.wall_list.spring_m[k].isZero(0) && s.wall_list.rolling_rad[k].isZero(0)) continue;
      r.wall_index.push_back(static_cast<std::int64_t>(w));
      r.wall_particle_id.push_back(p.id[static_cast<std::size_t>(s.wall_list.particle[k])]);
      springs.push_back(s.wall_list.spring_m[k]);
      rolling.push_back(s.wall_list.rolling_rad[k]);
    }
  }
  r.wall_tangential_spring_m = rows_of(springs);
  r.wall_rolling_spring_rad = rows_of(rolling);
  return r;
}

namespace {
/// Index of each stable id of the scene, looked up by id (a restart lists contacts by id).
class IndexOfId {
 public:
  explicit IndexOfId(const Particles& p) {
    for (std::size_t i = 0; i < p.size(); ++i) index_.emplace(p.id[i], i);
  }
  std::size_t operator()(std::int64_t id) const {
    const auto it = index_.find(id);
    if (it == index_.end())
      throw InputError(InputProblem{"", "restart contact id", std::to_string(id), "an id of the scene"});
    return it->second;
  }

 private:
  std::unordered_map<std::int64_t, std::size_t> index_;
};

void restore_pair_history(EngineState& s, const RestartState& r) {
  const IndexOfId index_of_id(s.particles);
  const bool with_rolling = r.pair_rolling_spring_rad.rows() == r.pair_tangential_spring_m.rows();
  for (std::size_t c = 0; c < r.pair_id_p.size(); ++c) {
    std::size_t i = index_of_id(r.pair_id_p[c]);
    std::size_t j = index_of_id(r.pair_id_q[c]);
    Vec3 spring = r.pair_tangential_spring_m.row(static_cast<Eigen::Index>(c)).transpose();
    Vec3 rolling =
        with_rolling ? Vec3(r.pair_rolling_spring_rad.row(static_cast<Eigen::Index>(c)).transpose()) : Vec3::Zero();
    // the list holds the pair in the row of its lower index; seen from the other sphere both
    // histories change sign (S follows u = v_q − v_p + …, θ follows ω_p − ω_q)
    if (i > j) {
      std::swap(i, j);
      spring = -spring;
      rolling = -rolling;
    }
    const auto begin = s.pairs.partner.begin() + s.pairs.row_start[i];
    const auto end = s.pairs.partner.begin() + s.pairs.row_start[i + 1];
    const auto it = std::lower_bound(begin, end, static_cast<int>(j));
    if (it == end || *it != static_cast<int>(j)) {
      throw InputError(InputProblem{"", "restart pair contact",
                                    std::to_string(r.pair_id_p[c]) + "-" + std::to_string(r.pair_id_q[c]),
                                    "a pair within reach in the restored positions"});
    }
    const auto k = static_cast<std::size_t>(it - s.pairs.partner.begin());
    s.pairs.spring_m[k] = spring;
    if (with_rolling) s.pairs.rolling_rad[k] = rolling;
  }
}

void restore_wall_history(EngineState& s, const RestartState& r) {
  const IndexOfId index_of_id(s.particles);
  for (std::size_t c = 0; c < r.wall_index.size(); ++c) {
    const auto w = static_cast<std::size_t>(r.wall_index[c]);
    const auto i = static_cast<int>(index_of_id(r.wall_particle_id[c]));
    if (w + 1 >= s.wall_list.wall_start.size()) {
      throw InputError(InputProblem{"", "restart wall index", std::to_string(w), "a wall of the scene"});
    }
    const auto begin = s.wall_list.particle.begin() + s.wall_list.wall_start[w];
    const auto end = s.wall_list.particle.begin() + s.wall_list.wall_start[w + 1];
    const auto it = std::lower_bound(begin, end, i);
    if (it == end || *it != i) {
      throw InputError(InputProblem{"", "restart wall contact", std::to_string(r.wall_particle_id[c]),
                                    "a particle within reach of wall " + std::to_string(w)});
    }
    const auto k = static_cast<std::size_t>(it - s.wall_list.particle.begin());
    s.wall_list.spring_m[k] = r.wall_tangential_spring_m.row(static_cast<Eigen::Index>(c)).transpose();
    if (r.wall_rolling_spring_rad.rows() == r.wall_tangential_spring_m.rows()) {
      s.wall_list.rolling_rad[k] = r.wall_rolling_spring_rad.row(static_cast<Eigen::Index>(c)).transpose();
    }
  }
}
}  // namespace

void Simulation::seed_pair_history(const RestartState& r) {
  require_not_started("a seeded contact history");
  start();
  restore_pair_history(*state_, r);
}

void Simulation::import_state(const RestartState& r) {
  if (r.id != particles_.id) {
    throw InputError(InputProblem{"", "restart.id", std::to_string(r.id.size()) + " ids",
                                  "the scene's " + std::to_string(particles_.id.size()) + " particle ids in order"});
  }
  state_.reset();
  copy_rows(r.position_m, particles_.position_m, "position");
  copy_rows(r.velocity_m_s, particles_.velocity_m_s, "velocity");
  copy_rows(r.spin_rad_s, particles_.spin_rad_s, "spin");
  start();
  EngineState& s = *state_;
  s.step = r.step;
  copy_rows(r.contact_force_N, s.contact_force_N, "contact_force");
  copy_rows(r.torque_Nm, s.torque_Nm, "torque");
  copy_rows(r.external_force_N, s.external_force_N, "external_force");
  copy_rows(r.friction_torque_Nm, s.friction_torque_Nm, "friction_torque");
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    s.dissipated_J[i] = r.dissipated_J[static_cast<Eigen::Index>(i)];
    s.external_work_J[i] = r.external_work_J[static_cast<Eigen::Index>(i)];
  }
  restore_pair_history(s, r);
  restore_wall_history(s, r);
  s.forces_valid = true;
}

}  // namespace tidepile::dem
