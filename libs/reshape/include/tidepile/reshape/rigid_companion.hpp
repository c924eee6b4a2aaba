#pragma once
// The settled pile frozen into a rigid body and flown from the pile's own start state: what the
// planet's torque alone does to the spin, beside which the flexible pile's change is read
// (paper §3.1 flies rigid and flexible rubble piles; docs/reshape.md, "spin").
#include "tidepile/body/flyby.hpp"
#include "tidepile/body/kepler.hpp"
#include "tidepile/core/vec.hpp"
#include "tidepile/dem/particles.hpp"

namespace tidepile::reshape {

struct RigidCompanion {
  double spin_rate_start_rad_s = 0, spin_rate_end_rad_s = 0;
  double spin_period_change = 0;  ///< P_end/P_start − 1, P = 2π/|ω|
  /// Angle between the principal axes' attitude the rigid body reaches at perigee and the fiducial
  /// target (0 from rigid_start_orientation up to its shooting residual).
  double perigee_attitude_offset_rad = 0;
};

/// The settled pile's principal axes as columns in simulation axes, the third along its angular
/// momentum: the BDY axes of the pile (start_orientation and the companion share them).
Mat3 pile_body_axes(const dem::Particles& pile);

/// The orientation (simulation axes → SPC) at the encounter start from which the pile, flown as a
/// rigid body with its present mean angular velocity I⁻¹L, meets `orbit.perigee_attitude` (BDY =
/// pile_body_axes → SPC) at perigee: the rigid flyby's spin shooting (body::run_flyby, spin epoch
/// "start"). `orbit` gives the perigee distance and speed, the start and end distances and rtol.
/// (A torque-free back-rotation R_p Rot(ω t₀) instead misses the attitude, because the tide's torque
/// slows the spin on the way in: by 3.3° at 5.6 R_E, 11.5° at 2.0 R_E; docs/reshape.md.)
Mat3 rigid_start_orientation(const dem::Particles& pile, body::FlybyConfig orbit, double planet_gm_m3_s2);

/// Flies `pile` as a rigid body (sphere masses at their positions, the inertia tensor with the
/// spheres' own moments, torque summed over the spheres) along `orbit` from t_start_s to t_end_s
/// (orbit times, perigee at 0, t_start_s < 0 < t_end_s), starting at orientation `sim_to_spc`
/// with the pile's mean angular velocity I⁻¹L; DOP853 at relative tolerance `rtol`.
/// `perigee_target` is the fiducial attitude (BDY → SPC) of the principal axes at perigee.
RigidCompanion rigid_companion(const dem::Particles& pile, const Mat3& sim_to_spc, const body::KeplerOrbit& orbit,
                               double planet_gm_m3_s2, double t_start_s, double t_end_s, const Quat& perigee_target,
                               double rtol);

}  // namespace tidepile::reshape
