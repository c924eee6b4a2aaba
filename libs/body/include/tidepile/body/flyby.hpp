#pragma once
// The rigid-body flyby (paper §2.2, §3.2): the body's state is imposed at perigee, integrated
// backward to the start distance and forward to the end distance, and recorded at a cadence.
#include <array>
#include <functional>
#include <string>

#include "tidepile/body/dop853.hpp"
#include "tidepile/body/kepler.hpp"
#include "tidepile/body/rigid_body.hpp"
#include "tidepile/core/vec.hpp"

namespace tidepile::body {

/// Geometry of a fiducial trajectory at perigee, in BDY: the direction from the body to the
/// planet and the orbit normal (direction of the body's orbital angular momentum about the
/// planet). Numbering (docs/flyby.md): planet along +x (1–4), +y (5–8), +z (9–12); in each set
/// two orbit planes, each with the normal along + (odd) or − (even) the remaining body axis.
struct FiducialGeometry {
  Vec3 planet_direction_body;
  Vec3 orbit_normal_body;
};
FiducialGeometry fiducial_geometry(int number);  ///< InputError unless 1 ≤ number ≤ 12

/// SPC convention: perigee on +x_SPC at t = 0, velocity +y_SPC there, orbit normal +z_SPC, so the
/// planet lies along −x_SPC seen from the body. The attitude (BDY → SPC) realising `geometry`.
Quat perigee_attitude(const FiducialGeometry& geometry);

/// The per-component error scale of the state (R, V, q, ω blocks): rtol × the larger block norm
/// of old and new state, floored by rtol × the block norm of `reference` (so that ω = 0 or a
/// state passing near zero still has a finite absolute tolerance).
ErrorScale rigid_state_scale(double rtol, const RigidState& reference);

/// Integrates the rigid body from (t0, s0) to t1 with DOP853; the quaternion is renormalised
/// after every accepted step (a projection onto the unit sphere, Hairer et al., Geometric
/// Numerical Integration, §IV.4). Returns the state at t1.
RigidState integrate_rigid_body(const RigidBody& body, double t0, const RigidState& s0, double t1, double rtol,
                                const StepObserver& observe = {}, Dop853Stats* stats = nullptr, bool dense = false);

enum class SpinEpoch { perigee, start };
SpinEpoch spin_epoch_from_name(const std::string& name);  ///< "perigee" or "start"
std::string to_string(SpinEpoch epoch);

struct FlybyConfig {
  double perigee_distance_m = 0;
  double perigee_speed_m_s = 0;
  double start_distance_m = 0;  ///< inbound
  double end_distance_m = 0;    ///< outbound
  Quat perigee_attitude = Quat::Identity();
  Vec3 spin_omega_body_rad_s = Vec3::Zero();  ///< ω in BDY at the spin epoch
  SpinEpoch spin_epoch = SpinEpoch::perigee;
  double rtol = 1e-12;      ///< the default: see the work-precision table in docs/flyby.md
  double cadence_s = 10.0;  ///< sample interval
};

/// The default sample interval: the largest value 1, 2 or 5 × 10^k s not above τ/400, τ = r_p/v_p
/// the perigee-passage time scale, so that 4-point cubic interpolation of the record stays below
/// the integration error near perigee at the default tolerance (docs/flyby.md: 10 s at 5.6 R_E,
/// 5 s at 4.0 R_E, 2 s at 2.0 R_E for 8.4 km/s).
double automatic_cadence_s(double perigee_distance_m, double perigee_speed_m_s);

/// Error estimates of a flyby (all dimensionless unless named).
struct FlybyErrors {
  double integration_error_estimate = 0;       ///< rtol × Σ accepted local error norms (both passes)
  double orbit_position_error_relative = 0;    ///< max |R_C − R_Kepler| / |R_Kepler| over the record
  double orbit_velocity_error_relative = 0;    ///< max |V_C − V_Kepler| / |V_Kepler|
  double energy_drift_relative = 0;            ///< max |E − E(0)| / |E(0)|, E the model's total energy
  double angular_momentum_drift_relative = 0;  ///< max |L − L(0)| / |L(0)|, L about the planet
  double interpolation_position_relative = 0;  ///< cubic interpolation of the record at mid-samples vs dense output
  double interpolation_attitude_rad = 0;
  double interpolation_omega_relative = 0;
  double spin_shooting_residual_relative = 0;  ///< |ω_start − ω_target| / |ω_target| (spin epoch "start")
};

using RowMatN4 = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
using RowMatN9 = Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>;

/// The flyby as recorded: one forward-in-time series, t = 0 at perigee.
struct FlybyRecord {
  VecX time_s;
  MatN3 position_m, velocity_m_s, acceleration_m_s2;  ///< R_C, V_C, d²R_C/dt² in SPC
  RowMatN4 quaternion;                                ///< (w, x, y, z), BDY → SPC
  MatN3 omega_rad_s, omega_dot_rad_s2;                ///< ω and dω/dt in BDY
  MatN3 planet_position_m;                            ///< the planet in SPC (fixed at the origin)
  RowMatN9 marker_position_m;                         ///< markers k = 0..2 in SPC at columns 3k..3k+2
  double perigee_time_s = 0, perigee_distance_m = 0, perigee_speed_m_s = 0;  ///< from the record
  Vec3 omega_perigee_rad_s = Vec3::Zero();  ///< ω in BDY imposed (or found) at perigee
  double start_time_s = 0, end_time_s = 0;
  FlybyErrors errors;
  Dop853Stats stats;  ///< both passes together
};

/// Runs the flyby: backward from perigee to the start time (when the Kepler orbit reaches
/// start_distance inbound), forward to the end time; samples at t = k·cadence plus both ends.
/// `markers_body_m` holds the markers' BDY positions (rows). `progress` gets the simulated time
/// done so far (seconds of |t| covered, both passes).
FlybyRecord run_flyby(const RigidBody& body, const MatN3& markers_body_m, const FlybyConfig& config,
                      const std::function<void(double)>& progress = {});

}  // namespace tidepile::body
