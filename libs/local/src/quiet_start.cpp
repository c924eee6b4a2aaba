#include "tidepile/local/quiet_start.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "tidepile/core/error.hpp"
#include "tidepile/core/progress.hpp"

namespace tidepile::local {

namespace {

/// Steps between two applications of the damping: often enough that exp(−γ t) is applied in
/// factors close to 1 (γ dt ≪ 1 per application), seldom enough to cost nothing next to a step.
constexpr std::int64_t damping_every_steps = 64;

}  // namespace

QuietStartOutcome settle_quietly(dem::Simulation& sim, const QuietStart& q) {
  const double dt = sim.config().dt_s;
  const std::int64_t applications_per_check =
      std::max<std::int64_t>(1, std::llround(q.check_interval_s / (dt * damping_every_steps)));
  // viscous damping F = −γ m v (and its torque −γ I ω) over one application: v ← v exp(−γ Δt)
  const double factor = std::exp(-q.damping_rate_1_s * dt * damping_every_steps);
  const std::int64_t first = sim.step_count();
  dem::GrainSleepState grains;
  const auto free = static_cast<double>(dem::free_grain_count(sim.particles()));
  // percent and ETA of the longest it may take: most piles are quiet well before
  Progress progress("tidepile-local quiet start (at most)", q.max_time_s);
  for (;;) {
    // A pile placed at rest is quiet only until its unbalanced forces move it: the level must hold
    // at every application over a whole check interval, not at one instant.
    double loudest_J = 0;
    const auto damp = [&](dem::Simulation& stepped, std::int64_t steps) {
      loudest_J = std::max(loudest_J, stepped.kinetic_energies().kinetic());
      stepped.damp_motion(
          steps == damping_every_steps ? factor : std::exp(-q.damping_rate_1_s * dt * static_cast<double>(steps)));
    };
    if (q.grains.grain_kinetic_energy_J > 0) {
      dem::advance_with_grain_sleep(sim, applications_per_check * damping_every_steps, q.grains, grains,
                                    damping_every_steps, damp);
    } else {
      for (std::int64_t k = 0; k < applications_per_check; ++k) {
        sim.step(damping_every_steps);
        damp(sim, damping_every_steps);
      }
      grains.moving_grain_steps += static_cast<double>(applications_per_check * damping_every_steps) * free;
    }
    const double elapsed_s = static_cast<double>(sim.step_count() - first) * dt;
    spdlog::debug("quiet start: {:.0f} s, kinetic energy at most {:.3g} J over the last {:.3g} s", elapsed_s, loudest_J,
                  q.check_interval_s);
    progress.update(elapsed_s);
    if (loudest_J <= q.kinetic_energy_J)
      return {elapsed_s, sim.kinetic_energies().kinetic(), sim.step_count() - first, grains.moving_grain_steps};
    if (elapsed_s >= q.max_time_s)
      throw InputError(InputProblem{
          "parameters", "quiet_kinetic_energy",
          fmt::format("a pile still at {:.3g} J after a quiet start of {:.0f} s", loudest_J, elapsed_s),
          fmt::format("at most {:.3g} J: the pile cannot settle (raise quiet_max_time or quiet_kinetic_energy)",
                      q.kinetic_energy_J)});
  }
}

}  // namespace tidepile::local
