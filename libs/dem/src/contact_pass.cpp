// The templated contact passes: one instantiation per combination of friction parts, picked
// from the materials present, so a scene pays only for the parts it uses.
#include <omp.h>

#include "contact_lanes.hpp"
#include "engine_state.hpp"

// The pair rows are compiled twice: for the build's target and, on x86-64, for AVX2. The second
// copy does the same IEEE operations in the same order (no FMA: the library is built with
// -ffp-contract=off, and Eigen keeps its SSE2 configuration, which the preprocessor fixed), so its
// results are bit-identical; its VEX three-operand encoding saves the register copies of SSE2
// (docs/BENCHMARKS.md: 14-16 % fewer instructions, ~5 % less time on pile2000).
#if defined(__x86_64__) && defined(__GNUC__)
#define TIDEPILE_DEM_WIDE_ISA 1
#define TIDEPILE_DEM_WIDE_TARGET [[gnu::target("avx2")]]
#else
#define TIDEPILE_DEM_WIDE_ISA 0
#endif

namespace tidepile::dem::detail {

bool cpu_supports(KernelIsa isa) {
#if TIDEPILE_DEM_WIDE_ISA
  if (isa == KernelIsa::avx2) return __builtin_cpu_supports("avx2") != 0;
  if (isa == KernelIsa::avx512) return __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("avx512f") != 0;
#endif
  return isa == KernelIsa::baseline;
}

KernelIsa resolve_kernel_isa(KernelIsa requested) {
  if (requested == KernelIsa::best_available) requested = KernelIsa::avx512;
  if (requested == KernelIsa::avx512 && !cpu_supports(requested)) requested = KernelIsa::avx2;
  if (requested == KernelIsa::avx2 && !cpu_supports(requested)) requested = KernelIsa::baseline;
  return requested;
}

namespace {

using NormalOnly = ContactModel<NoTangential, NoRolling, NoTwisting>;

template <class Model>
class ContactPassFor final : public ContactPass {
 public:
  void run(EngineState& s, const ForcePass& pass) const override {
    if constexpr (Model::has_friction_torque) std::fill(s.contacts_now.begin(), s.contacts_now.end(), 0);
    pairs(s, pass);
    walls(s, pass);
    if constexpr (Model::has_friction_torque) s.contacts_last.swap(s.contacts_now);
  }
  [[nodiscard]] std::string variant() const override { return Model::name(); }
  [[nodiscard]] std::string row_copy_name(const EngineState& s) const override { return row_copy(s).name; }
  [[nodiscard]] bool has_friction_torque() const override { return Model::has_friction_torque; }
  std::size_t rows_of_share(EngineState& s, const ForcePass& pass, const ThreadShare& share) const override {
    if constexpr (Model::has_friction_torque) {
      std::fill(s.contacts_now.begin() + s.pairs.block_start[share.first_block],
                s.contacts_now.begin() + s.pairs.block_start[share.end_block], 0);
    }
    return rows(s, pass, share, row_kernel(s));
  }
  void add_cross_slots(EngineState& s, std::span<const int> grains) const override {
    for (const int i : grains) add_grain_cross_slots(s, static_cast<std::size_t>(i));
  }
  std::size_t add_wall_contacts(EngineState& s, const ForcePass& pass, std::span<const int> candidates) const override {
    std::size_t touching = 0;
    std::size_t wall_index = 0;
    auto next = candidates.begin();
    std::apply(
        [&](const auto&... per_type) {
          (..., [&] {
            for (const auto& wall : per_type) {
              const int end = s.wall_list.wall_start[++wall_index];
              for (; next != candidates.end() && *next < end; ++next)
                touching += wall_contact(s, pass, wall, static_cast<std::size_t>(*next)) ? 1 : 0;
            }
          }());
        },
        s.walls.walls);
    return touching;
  }

 private:
  /// One pair (p, q = list.partner[k]); false when not touching (its history is cleared).
  TIDEPILE_DEM_KERNEL static bool pair(EngineState& s, const ForcePass& pass, std::size_t p, std::size_t k,
                                       ContactForces& out) {
    const Particles& parts = s.particles;
    PairList& list = s.pairs;
    const auto q = static_cast<std::size_t>(list.partner[k]);
    const Vec3 dx = s.separation(p, q);
    const double distance2 = dx.squaredNorm();
    const double reach = parts.radius_m[p] + parts.radius_m[q];
    if (distance2 >= reach * reach) {
      if constexpr (Model::needs_history) list.spring_m[k].setZero();
      if constexpr (Model::has_rolling_history) list.rolling_rad[k].setZero();
      return false;
    }
    ContactGeometry g =
        sphere_contact_geometry(dx, distance2, parts.radius_m[p], parts.radius_m[q], list.reduced_radius_m[k]);
    const PairMaterial& material = s.material(parts.material[p], parts.material[q]);
    if constexpr (Model::has_torque) {
      // a frictionless pair in a scene with friction elsewhere (smooth grains on a gravel floor):
      // its friction parts would give exactly zero, so it pays for the normal part only
      if (material.frictionless()) {
        out = NormalOnly::respond(g, s.kinematics(p), s.kinematics(q), material, list.damping_n_kg_s[k], 0.0,
                                  s.config.dt_s, pass.spring_dt_s, list.spring_m[k], list.rolling_rad[k]);
        if (!pass.record_dissipation) out.dissipated_J = 0;
        return true;
      }
    }
    if constexpr (Model::needs_history)
      set_half_step_geometry(g, dx - (0.5 * s.config.dt_s) * (parts.velocity_m_s[q] - parts.velocity_m_s[p]));
    out = Model::respond(g, s.kinematics(p), s.kinematics(q), material, list.damping_n_kg_s[k], list.damping_t_kg_s[k],
                         s.config.dt_s, pass.spring_dt_s, list.spring_m[k], list.rolling_rad[k]);
    if (!pass.record_dissipation) out.dissipated_J = 0;
    return true;
  }

  /// The pairs in a fixed decomposition into index blocks (PairList::block_start), independent of
  /// the thread count: a block's rows are processed in order by one thread, which adds each
  /// result directly to p and, when q is in the same block, to q; a result for a q in another
  /// block goes to its cross slot. Then every particle adds its cross slots by ascending row.
  /// Each particle thus sums the same terms in the same order for 1, 2 or N threads.
  static void pairs(EngineState& s, const ForcePass& pass) {
    PairList& list = s.pairs;
    const int threads = pass_threads(s.particles.size(), omp_get_max_threads());
    s.size_cross_slots(Model::has_friction_torque);
    std::size_t touching = 0;
    const RowKernel rows = row_kernel(s);
    // each thread its ThreadShare: the blocks' rows, then the cross slots of the blocks' moving
    // particles (only those own slots: a fixed q gets no reaction)
#pragma omp parallel num_threads(threads) reduction(+ : touching)
    { touching += rows_and_slots(s, pass, thread_share(list, omp_get_thread_num(), omp_get_num_threads()), rows); }
    s.stats.pair_contacts = touching;
  }

  /// One share's blocks' rows; returns its touching pairs.
  static std::size_t rows(EngineState& s, const ForcePass& pass, const ThreadShare& share,
                          std::size_t (*block_rows)(EngineState&, const ForcePass&, std::size_t)) {
    std::size_t touching = 0;
    for (std::size_t b = share.first_block; b < share.end_block; ++b) touching += block_rows(s, pass, b);
    return touching;
  }

  /// One thread's part of pairs(): its blocks' rows, a barrier of the team, its cross slots.
  static std::size_t rows_and_slots(EngineState& s, const ForcePass& pass, const ThreadShare& share,
                                    std::size_t (*block_rows)(EngineState&, const ForcePass&, std::size_t)) {
    const std::size_t touching = rows(s, pass, share, block_rows);
#pragma omp barrier
    for (std::size_t k = share.first_moving; k < share.end_moving; ++k)
      add_grain_cross_slots(s, static_cast<std::size_t>(s.moving[k]));
    return touching;
  }

  using RowKernel = std::size_t (*)(EngineState&, const ForcePass&, std::size_t);
  struct RowCopy {
    RowKernel rows;
    const char* name;  ///< what Simulation::kernel_isa() reports
  };
  static RowCopy row_copy(const EngineState& s) {
#if TIDEPILE_DEM_HAS_LANES
    // lanes only where every pair that can touch is frictional: in a scene of smooth grains on a
    // rough floor most pairs are normal-only, which the scalar rows do faster than the lanes' full
    // contact (docs/BENCHMARKS.md: 1.3x the time of the local stage's smooth pile)
    if constexpr (lanes::transcribed<Model>) {
      const bool branch_free =
          s.pairs.size() > s.config.branch_free_scan_min_pairs *
                               static_cast<std::size_t>(pass_threads(s.particles.size(), omp_get_max_threads()));
      if (s.every_pair_frictional && s.isa == KernelIsa::avx512) {
        if (branch_free) return {&lanes::avx512::block_rows<Model, ContactPassFor, true>, "avx512-lanes"};
        return {&lanes::avx512::block_rows<Model, ContactPassFor, false>, "avx512-lanes"};
      }
      if (s.every_pair_frictional && s.isa == KernelIsa::avx2) {
        if (branch_free) return {&lanes::avx2::block_rows<Model, ContactPassFor, true>, "avx2-lanes"};
        return {&lanes::avx2::block_rows<Model, ContactPassFor, false>, "avx2-lanes"};
      }
    }
#endif
#if TIDEPILE_DEM_WIDE_ISA
    if (s.isa != KernelIsa::baseline) return {&block_rows_wide, "avx2-rows"};
#endif
    return {&block_rows, "baseline"};
  }
  static RowKernel row_kernel(const EngineState& s) { return row_copy(s).rows; }
  static std::size_t block_rows(EngineState& s, const ForcePass& pass, std::size_t block) {
    return rows_of_block(s, pass, block);
  }
#if TIDEPILE_DEM_WIDE_ISA
  TIDEPILE_DEM_WIDE_TARGET static std::size_t block_rows_wide(EngineState& s, const ForcePass& pass,
                                                              std::size_t block) {
    return rows_of_block(s, pass, block);
  }
#endif

  /// The rows of one pair block, results added as pairs() describes.
  TIDEPILE_DEM_KERNEL static std::size_t rows_of_block(EngineState& s, const ForcePass& pass, std::size_t block) {
    const PairList& list = s.pairs;
    std::size_t touching = 0;
    ContactForces out;
    for (auto p = static_cast<std::size_t>(list.block_start[block]);
         p < static_cast<std::size_t>(list.block_start[block + 1]); ++p) {
      for (auto k = static_cast<std::size_t>(list.row_start[p]); k < static_cast<std::size_t>(list.row_start[p + 1]);
           ++k) {
        if (!pair(s, pass, p, k, out)) continue;
        ++touching;
        add_pair_result(s, p, k, out);
      }
    }
    return touching;
  }

 public:
  /// Adds one touching pair's result to p, and to q directly or through its cross slot (also for
  /// the lane copies, contact_lanes.inc).
  TIDEPILE_DEM_KERNEL static void add_pair_result(EngineState& s, std::size_t p, std::size_t k,
                                                  const ContactForces& out) {
    const PairList& list = s.pairs;
    if constexpr (Model::has_friction_torque) ++s.contacts_now[p];
    s.contact_force_N[p] += out.force_p_N;
    if constexpr (Model::has_torque) s.torque_Nm[p] += out.torque_p_Nm;
    if constexpr (Model::has_friction_torque) s.friction_torque_Nm[p] += out.friction_torque_p_Nm;
    s.dissipated_J[p] += out.dissipated_J;
    const int slot = list.cross_slot[k];
    if (slot == no_reaction) return;
    if (slot >= 0) {
      CrossResult& r = s.cross_results[static_cast<std::size_t>(slot)];
      r.force_N = -out.force_p_N;
      if constexpr (Model::has_torque) r.torque_Nm = out.torque_q_Nm;
      if constexpr (Model::has_friction_torque)
        s.cross_friction[static_cast<std::size_t>(slot)] = {-out.friction_torque_p_Nm, 1};
      return;
    }
    const auto q = static_cast<std::size_t>(list.partner[k]);
    s.contact_force_N[q] -= out.force_p_N;
    if constexpr (Model::has_torque) s.torque_Nm[q] += out.torque_q_Nm;
    if constexpr (Model::has_friction_torque) {
      s.friction_torque_Nm[q] -= out.friction_torque_p_Nm;
      ++s.contacts_now[q];
    }
  }

 private:
  /// Cross-block contributions to particle i, by ascending row; a slot of a pair that did not
  /// touch this step holds zeros (cleared below once read, so it never carries stale values).
  static void add_grain_cross_slots(EngineState& s, std::size_t i) {
    const PairList& list = s.pairs;
    for (auto c = static_cast<std::size_t>(list.cross_col_start[i]);
         c < static_cast<std::size_t>(list.cross_col_start[i + 1]); ++c) {
      CrossResult& r = s.cross_results[c];
      s.contact_force_N[i] += r.force_N;
      if constexpr (Model::has_torque) s.torque_Nm[i] += r.torque_Nm;
      r = CrossResult{};
      if constexpr (Model::has_friction_torque) {
        CrossFriction& f = s.cross_friction[c];
        s.friction_torque_Nm[i] += f.friction_torque_Nm;
        s.contacts_now[i] += f.touching;
        f = CrossFriction{};
      }
    }
  }

  /// Walls in their global order; within one wall every particle appears once, so the loop over
  /// its candidates is safely threaded and the per-particle order stays fixed.
  static void walls(EngineState& s, const ForcePass& pass) {
    int wall_index = 0;
    std::size_t touching = 0;
    std::apply(
        [&](const auto&... per_type) {
          (..., [&] {
            for (const auto& wall : per_type) touching += wall_contacts(s, pass, wall_index++, wall);
          }());
        },
        s.walls.walls);
    s.stats.wall_contacts = touching;
  }

  template <class WallType>
  static std::size_t wall_contacts(EngineState& s, const ForcePass& pass, int wall_index, const WallType& wall) {
    WallList& list = s.wall_list;
    const auto begin = static_cast<std::ptrdiff_t>(list.wall_start[static_cast<std::size_t>(wall_index)]);
    const auto end = static_cast<std::ptrdiff_t>(list.wall_start[static_cast<std::size_t>(wall_index) + 1]);
    std::size_t touching = 0;
#pragma omp parallel for schedule(static) reduction(+ : touching) if (end - begin > 256)\
    num_threads(pass_threads(s.particles.size(), omp_get_max_threads()))
    for (std::ptrdiff_t kk = begin; kk < end; ++kk)
      touching += wall_contact(s, pass, wall, static_cast<std::size_t>(kk)) ? 1 : 0;
    return touching;
  }

  /// Wall candidate k of the wall list (its wall: `wall`); false when not touching (its history is
  /// cleared).
  template <class WallType>
  static bool wall_contact(EngineState& s, const ForcePass& pass, const WallType& wall, std::size_t k) {
    WallList& list = s.wall_list;
    const auto i = static_cast<std::size_t>(list.particle[k]);
    const Particles& p = s.particles;
    const Vec3 dx = wall.closest_point(p.position_m[i]) - p.position_m[i];
    const double distance2 = dx.squaredNorm();
    if (distance2 >= p.radius_m[i] * p.radius_m[i]) {
      if constexpr (Model::needs_history) list.spring_m[k].setZero();
      if constexpr (Model::has_rolling_history) list.rolling_rad[k].setZero();
      return false;
    }
    const ContactGeometry g = wall_contact_geometry(dx, distance2, p.radius_m[i]);
    ContactForces out =
        Model::respond(g, s.kinematics(i), immovable, s.material(p.material[i], wall.material), list.damping_n_kg_s[k],
                       list.damping_t_kg_s[k], s.config.dt_s, pass.spring_dt_s, list.spring_m[k], list.rolling_rad[k]);
    s.contact_force_N[i] += out.force_p_N;
    s.torque_Nm[i] += out.torque_p_Nm;
    if constexpr (Model::has_friction_torque) {
      s.friction_torque_Nm[i] += out.friction_torque_p_Nm;
      ++s.contacts_now[i];
    }
    if (pass.record_dissipation) s.dissipated_J[i] += out.dissipated_J;
    return true;
  }
};

template <class T, class R>
std::unique_ptr<ContactPass> with_twisting(bool twisting) {
  if (twisting) return std::make_unique<ContactPassFor<ContactModel<T, R, TwistingConstantTorque>>>();
  return std::make_unique<ContactPassFor<ContactModel<T, R, NoTwisting>>>();
}

template <class T>
std::unique_ptr<ContactPass> with_rolling(bool rolling, RollingModel model, bool twisting) {
  if (!rolling) return with_twisting<T, NoRolling>(twisting);
  // a rolling spring turns with its pair when the tangential spring does
  if (model == RollingModel::spring_dashpot_slider)
    return with_twisting<T, RollingSpringDashpotSliderOf<SdsArms, T::turning>>(twisting);
  if (model == RollingModel::constant_torque_held)
    return with_twisting<T, RollingSpringDashpotSliderOf<HeldSrm12Arms, T::turning>>(twisting);
  return with_twisting<T, RollingConstantTorque>(twisting);
}

}  // namespace

std::unique_ptr<ContactPass> make_contact_pass(const std::vector<PairMaterial>& pair_materials, RollingModel model,
                                               bool spring_turns) {
  bool sliding = false, rolling = false, twisting = false;
  for (const PairMaterial& m : pair_materials) {
    sliding = sliding || m.mu_s > 0;
    rolling = rolling || m.mu_r > 0;
    twisting = twisting || m.mu_t > 0;
  }
  if (sliding && spring_turns) return with_rolling<TurningTangentialSpring>(rolling, model, twisting);
  if (sliding) return with_rolling<TangentialSpring>(rolling, model, twisting);
  return with_rolling<NoTangential>(rolling, model, twisting);
}

}  // namespace tidepile::dem::detail
