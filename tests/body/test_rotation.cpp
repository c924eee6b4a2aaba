// Rigid rotation: torque-free invariants, principal-axis spin, time reversibility, the two torques.
#include <gtest/gtest.h>

#include <cmath>

#include "body_fixtures.hpp"

namespace {
using namespace tidepile;
using namespace tidepile::body;
using namespace tidepile::body::testing;

constexpr double encounter_s = 2 * 4.04 * 3600.0;  // the default record's length

/// A body far from a massless planet: no force, no torque.
RigidState free_state(const Vec3& omega) {
  RigidState s;
  s.position_m = Vec3(1e9, 0, 0);
  s.attitude = Quat(Eigen::AngleAxisd(0.7, Vec3(1, -2, 0.5).normalized()));
  s.omega_rad_s = omega;
  return s;
}

TEST(Rotation, TorqueFreeTriaxialRotationConservesEnergyAndAngularMomentum) {
  const Model m = lattice_model(300);
  const RigidBody body = rigid_body(m, 0.0);
  const Vec3 omega0 = 6e-5 * Vec3(0.3, 0.5, 1.0).normalized();  // tumbling: all three components
  const RigidState s0 = free_state(omega0);
  const Mat3& I = body.inertia();
  const double energy0 = 0.5 * omega0.dot(I * omega0);
  const Vec3 L0 = s0.attitude * (I * omega0);  // spin angular momentum in SPC
  double worst_energy = 0, worst_L = 0, worst_L_vector = 0;
  integrate_rigid_body(
      body, 0.0, s0, encounter_s, 1e-12,
      [&](const DenseStep& step) {
        const RigidState s = RigidState::from_vector(step.y_new);
        const Vec3 L = s.attitude * (I * s.omega_rad_s);
        worst_energy = std::max(worst_energy, std::abs(0.5 * s.omega_rad_s.dot(I * s.omega_rad_s) / energy0 - 1));
        worst_L = std::max(worst_L, std::abs(L.norm() / L0.norm() - 1));
        worst_L_vector = std::max(worst_L_vector, (L - L0).norm() / L0.norm());
      },
      nullptr, false);
  EXPECT_LT(worst_energy, 1e-10);
  EXPECT_LT(worst_L, 1e-10);
  EXPECT_LT(worst_L_vector, 1e-10);  // the vector too: the attitude is integrated consistently
}

TEST(Rotation, SpinAboutAPrincipalAxisStaysPut) {
  const Model m = lattice_model(300);
  const RigidBody body = rigid_body(m, 0.0);
  for (int axis : {0, 2}) {  // the two stable axes: smallest and largest moment
    const double w = 2.0 * M_PI / (scene::spin_period_h * 3600.0);
    const RigidState s0 = free_state(w * Vec3::Unit(axis));
    const RigidState s1 = integrate_rigid_body(body, 0.0, s0, encounter_s, 1e-12);
    // Analytic: q(t) = q0 ⊗ exp(ω t / 2) about the fixed body axis.
    const Quat expected = s0.attitude * Quat(Eigen::AngleAxisd(w * encounter_s, Vec3::Unit(axis)));
    EXPECT_LT((s1.omega_rad_s - s0.omega_rad_s).norm() / w, 1e-12) << "axis " << axis;
    EXPECT_LT(attitude_angle_rad(s1.attitude, expected), 1e-10) << "axis " << axis;
  }
}

TEST(Rotation, BackwardThenForwardReturnsToThePerigeeState) {
  const Model m = lattice_model(500);
  const RigidBody body = rigid_body(m);
  const FlybyConfig c = default_flyby(1);
  RigidState perigee;
  perigee.position_m = Vec3(c.perigee_distance_m, 0, 0);
  perigee.velocity_m_s = Vec3(0, c.perigee_speed_m_s, 0);
  perigee.attitude = c.perigee_attitude;
  perigee.omega_rad_s = c.spin_omega_body_rad_s;
  const double t_start =
      -KeplerOrbit(body.gm(), c.perigee_distance_m, c.perigee_speed_m_s).time_to_distance_s(c.start_distance_m);
  const RigidState start = integrate_rigid_body(body, 0.0, perigee, t_start, c.rtol);
  const RigidState back = integrate_rigid_body(body, t_start, start, 0.0, c.rtol);
  EXPECT_GT(attitude_angle_rad(start.attitude, perigee.attitude), 0.1);  // it did turn
  EXPECT_LT(attitude_angle_rad(back.attitude, perigee.attitude), 1e-9);
  EXPECT_LT((back.omega_rad_s - perigee.omega_rad_s).norm() / perigee.omega_rad_s.norm(), 1e-9);
  EXPECT_LT((back.position_m - perigee.position_m).norm() / c.perigee_distance_m, 1e-10);
}

TEST(Rotation, SummedSphereTorqueMatchesGravityGradientToSecondOrder) {
  // A random (not centrally symmetric) packing, so that the octupole term is present: the
  // difference of the two torques is then O((size/R)³)·GM M/R, the torques O((size/R)²)·GM M/R,
  // i.e. the difference falls as R⁻⁴ while the torque falls as R⁻³.
  const Model m = to_model(random_packing(default_ellipsoid(), {{19.3, 20}, {9.7, 150}}, 7));
  const RigidBody exact = rigid_body(m, scene::planet_gm_m3_s2, TorqueModel::spheres);
  const RigidBody gradient = rigid_body(m, scene::planet_gm_m3_s2, TorqueModel::gravity_gradient);
  const Mat3 A = Quat(Eigen::AngleAxisd(0.9, Vec3(0.3, -1, 0.6).normalized())).toRotationMatrix();
  const Vec3 direction = Vec3(0.8, 0.5, -0.3).normalized();
  const double size = default_ellipsoid().semi_axes_m.x();
  double prev_difference = 0, prev_torque = 0;
  for (double ratio : {25.0, 50.0, 100.0, 200.0}) {
    const Vec3 R = ratio * size * direction;
    const Vec3 t_exact = exact.sphere_loads(R, A).torque_body_N_m;
    const Vec3 t_gradient = gradient.gravity_gradient_loads(R, A).torque_body_N_m;
    const double difference = (t_exact - t_gradient).norm(), torque = t_exact.norm();
    EXPECT_LT(difference / torque, 3.0 / ratio) << "R/a = " << ratio;  // relative: first order in a/R
    if (prev_difference > 0) {
      EXPECT_NEAR(std::log2(prev_torque / torque), 3.0, 0.05) << "R/a = " << ratio;
      EXPECT_NEAR(std::log2(prev_difference / difference), 4.0, 0.2) << "R/a = " << ratio;
    }
    prev_difference = difference;
    prev_torque = torque;
  }
}

}  // namespace
