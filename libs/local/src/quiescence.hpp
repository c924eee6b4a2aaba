#pragma once
// Private to libs/local: quiescence's stepping between two recording points (local_run.hpp's
// Quiescence), whole-pile sleep and grain quiescence's sub-scenes.
#include <cstdint>

#include "tidepile/dem/simulation.hpp"
#include "tidepile/frames/local_frame_force.hpp"
#include "tidepile/local/local_run.hpp"

namespace tidepile::local::detail {

/// Advances `sim` to `target` (the next recording point) under `q`: integrating the awake pile,
/// or its moving grains alone, and skipping the steps of a sleeping one. At `target` the whole
/// pile stands in `sim` again; `sleep` says what sleeps and is frozen.
void advance_quiescent(dem::Simulation& sim, std::int64_t target, const Quiescence& q, SleepState& sleep,
                       const frames::ForcingClock& clock, const frames::SiteInterpolant& forcing);

}  // namespace tidepile::local::detail
