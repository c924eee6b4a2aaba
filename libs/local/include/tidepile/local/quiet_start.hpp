#pragma once
// The quiet start of a local run (issue 31): before the hold and the window, the pile is brought
// to rest under the forcing at the window start by a global viscous damping, so that the run
// starts from a kinetic-energy floor the tide can rise above (the paper's gravel pile "remains
// very small (~1e-14 J)", §3.3), not from the ~1e-8 J a build under uniform gravity leaves.
#include <cstdint>
#include <string>

#include "tidepile/dem/grain_sleep.hpp"
#include "tidepile/dem/simulation.hpp"

namespace tidepile::local {

struct QuietStart {
  double damping_rate_1_s = 0;    ///< γ: free motion decays as exp(−γ t); 0: no quiet start
  double kinetic_energy_J = 0;    ///< it ends once the free grains' kinetic energy is at most this
  double max_time_s = 0;          ///< a pile not that quiet by then cannot settle: InputError
  double check_interval_s = 1.0;  ///< simulated time between two looks at the kinetic energy
  /// Grain quiescence during the quiet start (grain_kinetic_energy_J > 0): the grains that stay
  /// below that level are held while the loud ones and their rings are damped and integrated.
  dem::SteadyGrainSleep grains;
};

/// What a quiet start reached (all zero when there was none).
struct QuietStartOutcome {
  double time_s = 0;            ///< simulated time it took
  double kinetic_energy_J = 0;  ///< the free grains' kinetic energy at its end
  std::int64_t steps = 0;
  double moving_grain_steps = 0;  ///< Σ over its steps of the free grains integrated (all, without grain quiescence)
};

/// The scene a quiet start left at step 0 and the fingerprint of everything it depended on (the
/// pile, the forcing, the code, the parameters that act before step 0), kept so that another run
/// from the same start takes it over instead of damping its own: a no-flyby reference and its
/// flyby run are the same run until their forcings part, quiet start included.
struct QuietStartState {
  dem::RestartState state;
  std::string fingerprint;
};

/// Damps `sim` (a scene whose forcing stands still) from its current state until its kinetic
/// energy has stayed at most q.kinetic_energy_J for a whole q.check_interval_s. Throws InputError,
/// with the energy reached and the level, when q.max_time_s passes first.
QuietStartOutcome settle_quietly(dem::Simulation& sim, const QuietStart& q);

}  // namespace tidepile::local
