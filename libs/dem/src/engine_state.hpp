#pragma once
// Private to libs/dem: the integrator's arrays, shared by the non-template integrator
// (simulation.cpp, neighbours.cpp) and the templated contact passes (contact_pass.hpp).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "tidepile/dem/contact_model.hpp"
#include "tidepile/dem/simulation.hpp"

namespace tidepile::dem::detail {

/// Half Verlet list in CSR form: row i holds partners j > i in ascending order. Each row's
/// order, and the transposed view (pairs (a, k), a < k, ascending a), fix the order in which
/// forces are summed on a particle, so the result does not depend on threads or on when the
/// list was rebuilt.
struct PairList {
  std::vector<int> row_start{0};
  std::vector<int> partner;
  std::vector<int> col_start{0};
  std::vector<int> col_pair;
  std::vector<double> damping_n_kg_s;
  std::vector<double> damping_t_kg_s;
  std::vector<double> reduced_radius_m;
  std::vector<Vec3> spring_m;     ///< tangential history, zero when not touching
  std::vector<Vec3> rolling_rad;  ///< rolling-spring history of the SDS model, zero otherwise
  // Fixed decomposition of the rows into index blocks for threading (see contact_pass.cpp):
  std::vector<int> block_start;  ///< first particle of each block, and N
  std::vector<std::size_t>
      block_moving_start;  ///< rank in EngineState::moving of each block's first moving particle, and m
  std::vector<std::size_t>
      block_work_prefix;  ///< listed pairs + moving particles of the blocks before each, and the total
  /// per pair: its slot when q lies in another block than p, −1 when in the same one, or
  /// no_reaction when q is fixed (its reaction would never be used: a fixed particle does not move)
  std::vector<int> cross_slot;
  std::vector<int> cross_col_start;  ///< per particle: its cross slots, contiguous, by ascending row
  std::size_t cross_slot_count = 0;
  /// The fixed particles, ascending, whose row holds pairs: the rows add reactions to those alone
  /// (a floor listed after the moving grains has none)
  std::vector<int> fixed_with_rows;
  [[nodiscard]] std::size_t size() const { return partner.size(); }
};

/// PairList::cross_slot of a pair whose q is fixed: nothing is added to q.
inline constexpr int no_reaction = -2;

/// The pair rows are split into index blocks of about this many moving particles, their number a
/// power of two in [2, max_pair_blocks]: set by the scene alone, so results do not depend on the
/// thread count (parallelism is capped at the block count for the pair pass). Fewer, larger blocks
/// send fewer pairs through a cross slot (docs/BENCHMARKS.md: 8 blocks for the local stage's 1683
/// grains ran 6 % faster on 2 threads than 16).
inline constexpr std::size_t moving_particles_per_pair_block = 200;
inline constexpr std::size_t max_pair_blocks = 16;
/// The power of two nearest (in ratio) m / moving_particles_per_pair_block, within [2, max_pair_blocks]
/// (neighbours.cpp); block b then starts at the moving particle of rank b·m/blocks.
std::size_t pair_block_count(std::size_t moving);

/// What a pair whose q lies in another block leaves for q. Its reader is often another core, so a
/// slot holds only the force and torque (48 bytes); the constant-torque models' part is apart
/// (CrossFriction).
struct CrossResult {
  Vec3 force_N = Vec3::Zero();
  Vec3 torque_Nm = Vec3::Zero();
};
/// The rest of a cross slot for a model with a friction torque (has_friction_torque).
struct CrossFriction {
  Vec3 friction_torque_Nm = Vec3::Zero();
  int touching = 0;  ///< 1 when the pair touched (counted only for the constant-torque caps)
};

/// Particles within reach of each wall (global wall index: planes, disks, cylinders, cones).
struct WallList {
  std::vector<int> wall_start{0};
  std::vector<int> particle;
  std::vector<double> damping_n_kg_s;
  std::vector<double> damping_t_kg_s;
  std::vector<Vec3> spring_m;
  std::vector<Vec3> rolling_rad;
};

/// What one force evaluation does besides forces: the initial evaluation neither advances springs
/// nor books dissipation.
struct ForcePass {
  double spring_dt_s;
  bool record_dissipation;
};

/// The blocks, and their moving particles, that one thread of a pass works on: a contiguous run
/// of blocks of about equal work, the same in every pass of a step, so that a grain's data stays in
/// the cache of the core that kicks it and computes its contacts. Which thread takes which block
/// never changes a result (the blocks alone fix the order of every sum).
struct ThreadShare {
  std::size_t first_block = 0, end_block = 0;
  std::size_t first_moving = 0, end_moving = 0;  ///< ranks in EngineState::moving
};
ThreadShare thread_share(const PairList& list, int thread, int threads);
/// Ranks in `fixed` (fixed particles' indices, ascending) of those within a share's blocks.
std::pair<std::size_t, std::size_t> fixed_of_share(const PairList& list, const std::vector<int>& fixed,
                                                   const ThreadShare& share);

/// The merged region's order of kicks (simulation.cpp, forces_then_kicks). Thread t's rows read the
/// state of their partners in higher threads' blocks; only those grains (`dependent`, with the
/// grains that share their cache lines) must wait for the lower threads' rows before their cross
/// slots, walls and kick, the rest go on at once. Each share's moving grains are listed independent
/// first, then dependent. Made for one list build and thread
/// count; the kick order never changes a result (each grain's kick reads only its own sums).
struct KickOrder {
  std::vector<int> grains;                   ///< moving grain indices, share by share
  std::vector<std::size_t> dependent_start;  ///< per thread: where its dependent grains start in grains
  /// The wall candidates (WallList indices) of those grains: per thread, of its independent grains,
  /// then of its dependent ones, each ascending; thread t's start at wall_start[2t], its dependent
  /// ones' at wall_start[2t + 1].
  std::vector<int> walls;
  std::vector<std::size_t> wall_start{0};
  int threads = 0;
  std::int64_t list_build = -1;  ///< NeighbourStats::rebuilds when made

  /// Some of a thread's moving grains and their wall candidates.
  struct Part {
    std::span<const int> grains, walls;
  };
  /// Thread t's grains that no lower thread's rows read, and those they do.
  [[nodiscard]] std::pair<Part, Part> of_share(const ThreadShare& share, int thread) const {
    const auto t = static_cast<std::size_t>(thread);
    const auto part = [](const std::vector<int>& v, std::size_t first, std::size_t end) {
      return std::span<const int>(v).subspan(first, end - first);
    };
    return {
        {part(grains, share.first_moving, dependent_start[t]), part(walls, wall_start[2 * t], wall_start[2 * t + 1])},
        {part(grains, dependent_start[t], share.end_moving),
         part(walls, wall_start[2 * t + 1], wall_start[2 * t + 2])}};
  }
};
/// The kick order of the lists for `threads` threads (neighbours.cpp).
KickOrder make_kick_order(const PairList& list, const WallList& walls, const std::vector<int>& moving, int threads,
                          std::int64_t list_build);

/// One thread's hand-off in the merged region: the count of the merged passes whose rows it has
/// finished (a cache line of its own, so that the waiting thread's reads do not slow the writer).
struct alignas(64) RowsDone {
  std::atomic<std::int64_t> passes{0};
};

/// Asks for the cache line holding `address` with intent to write: x86's PREFETCHW (a no-op on the
/// x86 CPUs that lack it), the compiler's write prefetch elsewhere. Changes no result.
TIDEPILE_DEM_KERNEL void prefetch_for_write(const void* address) {
#if defined(__x86_64__) && defined(__GNUC__)
  asm volatile("prefetchw %0" ::"m"(*static_cast<const char*>(address)));
#else
  __builtin_prefetch(address, 1);
#endif
}

struct EngineState;

/// The kicks of `width` consecutive grains at once (kick_set of kick_lanes.inc for one instruction
/// set), or none (width 1: grain by grain).
struct KickSet {
  double (*kick)(EngineState&, std::size_t, double, double, double) = nullptr;
  std::size_t width = 1;
};

/// Below this many particles the passes run on one thread (same results, no fork/join cost).
inline constexpr std::size_t min_particles_per_thread = 128;

/// Threads the passes use for n particles: all OpenMP allows, unless the scene is tiny.
inline int pass_threads(std::size_t n, int max_threads) { return n < min_particles_per_thread * 2 ? 1 : max_threads; }

struct EngineState {
  EngineState(Particles& p, const WallSet& w, const std::vector<std::unique_ptr<ForceTerm>>& terms,
              const SimulationConfig& c)
      : particles(p), walls(w), force_terms(terms), config(c) {}
  Particles& particles;
  const WallSet& walls;
  const std::vector<std::unique_ptr<ForceTerm>>& force_terms;
  /// How many of the leading force terms are per_grain(): the kick–drift pass adds those, each
  /// thread for the grains it drifts; Simulation::advance adds the rest after them, so every grain sums
  /// the terms in their order.
  std::size_t grain_terms = 0;
  SimulationConfig config;
  int material_count = 0;
  std::vector<PairMaterial> pair_materials;  ///< [a * material_count + b]
  std::vector<Vec3> contact_force_N, torque_Nm, external_force_N;
  std::vector<Vec3> friction_torque_Nm;  ///< rolling + twisting part of torque_Nm (empty when the model has none)
  /// Contacts of each grain at the last evaluation, and the count being made by the current one
  /// (both empty when the model has no constant-torque friction, whose caps share them).
  std::vector<int> contacts_last, contacts_now;
  std::vector<Vec3> velocity_pred, spin_pred, displacement_m;
  std::vector<double> dissipated_J, external_work_J;
  /// Indices of the particles that move and of the fixed ones, ascending: the kicks and the force
  /// terms visit only the first (a rough floor of fixed spheres costs nothing there).
  std::vector<int> moving, fixed;
  PairList pairs;
  WallList wall_list;
  std::vector<CrossResult> cross_results;     ///< per cross slot, zero unless written this pass
  std::vector<CrossFriction> cross_friction;  ///< likewise, read and written by friction-torque models only
  KickOrder kick_order;                       ///< of the merged region
  std::vector<RowsDone> rows_done;            ///< per thread of the merged region
  std::int64_t merged_passes = 0;             ///< merged regions run: the token of RowsDone
  std::int64_t step = 0;
  bool forces_valid = false;
  KernelIsa isa = KernelIsa::baseline;  ///< the instruction set of the pair rows (contact_pass.cpp)
  /// Every pair that can touch (a moving grain's material with any present) has a friction part:
  /// the condition for the pair rows on SIMD lanes (contact_lanes.hpp).
  bool every_pair_frictional = false;
  NeighbourStats stats;

  [[nodiscard]] const PairMaterial& material(int a, int b) const {
    return pair_materials[static_cast<std::size_t>(a * material_count + b)];
  }
  /// The inverse inertia a constant-torque cap may spend is the grain's 1/I divided among its k
  /// contacts of the last evaluation: k capped torques then remove at most the cap fraction of the
  /// rolling rate together (a row-sum bound on the linearised update), not k times it.
  [[nodiscard]] TIDEPILE_DEM_KERNEL SphereKinematics kinematics(std::size_t i) const {
    const double shares = contacts_last.empty() ? 1.0 : std::max(1, contacts_last[i]);
    return {particles.velocity_m_s[i],  particles.spin_rad_s[i],
            velocity_pred[i],           spin_pred[i],
            particles.inv_mass_1_kg[i], particles.inv_inertia_1_kg_m2[i] * shares};
  }
  /// x_q − x_p with the minimum-image convention on periodic axes (positions are kept in the box).
  [[nodiscard]] Vec3 separation(std::size_t p, std::size_t q) const {
    Vec3 dx = particles.position_m[q] - particles.position_m[p];
    wrap_separation(dx);
    return dx;
  }
  /// The cross slots of the current list (new ones zero); their friction part only for a model
  /// that has one.
  void size_cross_slots(bool with_friction_torque) {
    cross_results.resize(pairs.cross_slot_count);
    if (with_friction_torque) cross_friction.resize(pairs.cross_slot_count);
  }
  void wrap_separation(Vec3& dx) const {
    const Box& b = config.box;
    if (b.periodic_x) wrap_axis(dx.x(), b.hi_m.x() - b.lo_m.x());
    if (b.periodic_y) wrap_axis(dx.y(), b.hi_m.y() - b.lo_m.y());
  }
  static void wrap_axis(double& d, double length) {
    if (d > 0.5 * length) {
      d -= length;
    } else if (d < -0.5 * length) {
      d += length;
    }
  }
};

/// Rebuilds the Verlet and wall lists from the current positions, carrying the history of pairs
/// that stay in the list (neighbours.cpp).
void rebuild_lists(EngineState& s);

/// The variant-specific part: contact forces of all pairs and walls (contact_pass.hpp).
class ContactPass {
 public:
  virtual ~ContactPass() = default;
  virtual void run(EngineState& s, const ForcePass& pass) const = 0;
  [[nodiscard]] virtual bool has_friction_torque() const = 0;
  [[nodiscard]] virtual std::string variant() const = 0;
  /// The copy of the pair rows this state runs: baseline, avx2-rows, avx2-lanes or avx512-lanes.
  [[nodiscard]] virtual std::string row_copy_name(const EngineState& s) const = 0;
  /// The rows of the pair part of run() for one thread's share: the share's contact counts zeroed,
  /// then its blocks' rows. Returns the share's touching pairs.
  virtual std::size_t rows_of_share(EngineState& s, const ForcePass& pass, const ThreadShare& share) const = 0;
  /// The cross slots of these moving grains added to them, once every row that writes them is done.
  virtual void add_cross_slots(EngineState& s, std::span<const int> grains) const = 0;
  /// These wall candidates (indices into the wall list, ascending), after their grains' pair sums;
  /// returns how many touch.
  virtual std::size_t add_wall_contacts(EngineState& s, const ForcePass& pass,
                                        std::span<const int> candidates) const = 0;
};

/// Whether this CPU runs the pair kernel's copy for `isa` (only baseline off x86-64).
bool cpu_supports(KernelIsa isa);
/// The copy that runs for a request: the request, or the widest supported set below it.
KernelIsa resolve_kernel_isa(KernelIsa requested);

/// Picks the instantiation for the friction coefficients present (contact_pass.cpp).
std::unique_ptr<ContactPass> make_contact_pass(const std::vector<PairMaterial>& pair_materials, RollingModel rolling,
                                               bool spring_turns);

}  // namespace tidepile::dem::detail
