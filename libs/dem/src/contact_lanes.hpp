#pragma once
// Several sphere–sphere contacts at once on SIMD lanes: the frictional contact of
// contact_model.hpp (tangential spring, rolling and twisting parts) transcribed operation for
// operation, so each lane rounds exactly as the scalar model does (test
// ContactLanes.EachLaneEqualsTheScalarModel and
// Determinism.LaneAndBaselineKernelsBitIdentical). The scalar model stays the reference and the
// home of the equations and their sources; this code only changes how many contacts one
// instruction stream carries. Why: a contact is a chain of dependent square roots and divisions
// that out-of-order execution cannot overlap with the next contact's, so one contact per chain
// leaves the core idle (docs/BENCHMARKS.md, "Contacts on SIMD lanes").
// Branches of the scalar model become selects: both sides are computed, the taken one is kept
// bit for bit (an untaken side may hold inf or NaN, never read).
// Two copies: 4 lanes for AVX2, 8 for AVX-512 (contact_lanes.inc, compiled once for each), used
// where every pair that can touch is frictional (ContactPassFor::row_copy).
// kick_lanes.inc does the same for the kicks of consecutive grains (simulation.cpp, kick_grains).
// GCC 12 or later (its `#pragma GCC target` regions, which clang ignores, and
// __builtin_shufflevector); any other compiler builds the scalar rows alone.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#include <immintrin.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "engine_state.hpp"

#define TIDEPILE_DEM_HAS_LANES 1

namespace tidepile::dem::detail::lanes {
/// The scalar model's parts that this file transcribes: the tangential spring, any rolling part,
/// and either twisting part. Other models run the scalar rows.
template <class Model>
inline constexpr bool transcribed =
    (std::is_same_v<typename Model::tangential, TangentialSpring> ||
     std::is_same_v<typename Model::tangential,
                    TurningTangentialSpring>)&&(std::is_same_v<typename Model::rolling, NoRolling> ||
                                                std::is_same_v<typename Model::rolling, RollingConstantTorque> ||
                                                is_rolling_spring_dashpot_slider<
                                                    typename Model::rolling>)&&(std::is_same_v<typename Model::twisting,
                                                                                               NoTwisting> ||
                                                                                std::is_same_v<typename Model::twisting,
                                                                                               TwistingConstantTorque>);
}  // namespace tidepile::dem::detail::lanes

/// Lane code is always inlined into its copy's block_rows, compiled for that copy's set.
#define TIDEPILE_LANE [[gnu::always_inline]] inline

#pragma GCC push_options
#pragma GCC target("avx2")
#define TIDEPILE_LANES_NS avx2
#define TIDEPILE_LANES_WIDTH 4
#include "contact_lanes.inc"
#include "kick_lanes.inc"
#undef TIDEPILE_LANES_NS
#undef TIDEPILE_LANES_WIDTH
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,avx512f")
#define TIDEPILE_LANES_NS avx512
#define TIDEPILE_LANES_WIDTH 8
#include "contact_lanes.inc"
#include "kick_lanes.inc"
#undef TIDEPILE_LANES_NS
#undef TIDEPILE_LANES_WIDTH
#pragma GCC pop_options

#undef TIDEPILE_LANE

namespace tidepile::dem::detail::lanes {
/// The copy of kick_set for `isa`, or none (width 1) for the baseline.
template <bool external, bool limited, bool second, bool first>
KickSet kick_set_for(KernelIsa isa) {
  if (isa == KernelIsa::avx512) return {&avx512::kick_set<external, limited, second, first>, avx512::width};
  if (isa == KernelIsa::avx2) return {&avx2::kick_set<external, limited, second, first>, avx2::width};
  return {};
}
}  // namespace tidepile::dem::detail::lanes
#endif
