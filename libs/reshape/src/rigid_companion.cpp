#include "tidepile/reshape/rigid_companion.hpp"

#include <algorithm>
#include <limits>

#include "tidepile/body/flyby.hpp"
#include "tidepile/body/rigid_body.hpp"
#include "tidepile/reshape/diagnostics.hpp"

namespace tidepile::reshape {

namespace {

Mat3 body_axes(const PileState& s) {
  Mat3 axes = s.principal_axes;
  if (axes.col(2).dot(s.angular_momentum_kg_m2_s) < 0) axes.col(2) *= -1, axes.col(0) *= -1;
  return axes;
}

/// The pile frozen: BDY = the simulation axes, origin at the centre of mass.
struct FrozenPile {
  body::RigidBody rigid;
  Mat3 axes;         ///< pile_body_axes
  Vec3 omega_rad_s;  ///< I⁻¹L, simulation axes
};

FrozenPile frozen(const dem::Particles& pile, double planet_gm_m3_s2) {
  const PileState s = pile_state(pile);
  MatN3 position(static_cast<Eigen::Index>(pile.size()), 3);
  VecX mass(static_cast<Eigen::Index>(pile.size()));
  for (std::size_t i = 0; i < pile.size(); ++i) {
    position.row(static_cast<Eigen::Index>(i)) = (pile.position_m[i] - s.centre_m).transpose();
    mass(static_cast<Eigen::Index>(i)) = pile.mass_kg[i];
  }
  const Mat3 axes = body_axes(s);
  const Mat3 inertia = axes * s.principal_moments_kg_m2.asDiagonal() * axes.transpose();
  return {body::RigidBody(position, mass, inertia, planet_gm_m3_s2, body::TorqueModel::spheres), axes, s.omega_rad_s};
}

Quat quaternion_row(const body::RowMatN4& q, Eigen::Index row) { return {q(row, 0), q(row, 1), q(row, 2), q(row, 3)}; }

}  // namespace

Mat3 pile_body_axes(const dem::Particles& pile) { return body_axes(pile_state(pile)); }

Mat3 rigid_start_orientation(const dem::Particles& pile, body::FlybyConfig orbit, double planet_gm_m3_s2) {
  const FrozenPile f = frozen(pile, planet_gm_m3_s2);
  orbit.perigee_attitude = Quat(orbit.perigee_attitude.toRotationMatrix() * f.axes.transpose());  // sim axes → SPC
  orbit.spin_omega_body_rad_s = f.omega_rad_s;
  orbit.spin_epoch = body::SpinEpoch::start;
  orbit.cadence_s = std::numeric_limits<double>::max();  // only the two ends are wanted
  const MatN3& markers = f.rigid.positions();
  const body::FlybyRecord record =
      body::run_flyby(f.rigid, markers.topRows(std::min<Eigen::Index>(3, markers.rows())), orbit);
  return quaternion_row(record.quaternion, 0).normalized().toRotationMatrix();
}

RigidCompanion rigid_companion(const dem::Particles& pile, const Mat3& sim_to_spc, const body::KeplerOrbit& orbit,
                               double planet_gm_m3_s2, double t_start_s, double t_end_s, const Quat& perigee_target,
                               double rtol) {
  const FrozenPile f = frozen(pile, planet_gm_m3_s2);
  const body::KeplerState start = orbit.state_at(t_start_s);
  body::RigidState state;
  state.position_m = start.position_m, state.velocity_m_s = start.velocity_m_s;
  state.attitude = Quat(sim_to_spc).normalized();
  state.omega_rad_s = f.omega_rad_s;
  const body::RigidBody& rigid = f.rigid;
  const Mat3& axes = f.axes;
  const body::RigidState perigee = body::integrate_rigid_body(rigid, t_start_s, state, 0.0, rtol);
  const body::RigidState end = body::integrate_rigid_body(rigid, 0.0, perigee, t_end_s, rtol);
  RigidCompanion c;
  c.spin_rate_start_rad_s = state.omega_rad_s.norm();
  c.spin_rate_end_rad_s = end.omega_rad_s.norm();
  c.spin_period_change = c.spin_rate_start_rad_s / c.spin_rate_end_rad_s - 1;
  const Quat principal_at_perigee(perigee.attitude.toRotationMatrix() * axes);
  c.perigee_attitude_offset_rad = body::attitude_angle_rad(principal_at_perigee, perigee_target);
  return c;
}

}  // namespace tidepile::reshape
