// Sliding, rolling and twisting friction of one sphere on a plane against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "dem_scenes.hpp"

using namespace tidepile;
using namespace tidepile::dem;
using namespace tidepile::dem::test;

namespace {
constexpr double g_m_s2 = 9.81;
// stiff enough that the overlap (m g / k_n ≈ 1e-4 r) does not shift the lever arms measurably
constexpr double k_n = 1e5, k_t = 2.0 / 7.0 * k_n;

double time_step(const Material& m) { return contact_duration_s(m.k_n_kg_s2, sphere_mass_kg(), m.eps_n) / 100; }

/// Slip velocity of the contact point for rolling along +x on the floor: v_x − r ω_y.
double slip_m_s(const Particles& p) { return p.velocity_m_s[0].x() - radius_m * p.spin_rad_s[0].y(); }
}  // namespace

// A sphere launched sliding with v0 and no spin: Coulomb friction μ g decelerates it and spins it
// up until v = 5/7 v0 (rolling without slipping), after sliding 12/49 v0²/(μ g).
TEST(Friction, SlidingSphereStartsRollingAtFiveSevenths) {
  const double mu_s = 0.43, v0 = 0.1;
  // 10× stiffer than the other cases: the elastic pre-slip while the spring builds up to μ_s|F_N|
  // (≈ μ_s m g/(k_t v0)) is then 0.2% of the slip time, so the rigid-Coulomb closed form applies
  const Material m = custom_material(mu_s, 0, 0, 0.5, 0.3, 10 * k_n, 10 * k_t);
  auto sim = sphere_on_plane(m, g_m_s2, time_step(m));
  sim->particles_mut().velocity_m_s[0] = Vec3(v0, 0, 0);
  double previous_slip = v0, previous_x = 0;
  double slip_distance = -1, v_at_transition = 0;
  for (int k = 0; k < 20000 && slip_distance < 0; ++k) {
    sim->step();
    const double slip = slip_m_s(sim->particles());
    const double x = sim->particles().position_m[0].x();
    if (slip <= 0) {  // stick begins: interpolate to slip = 0
      const double f = previous_slip / (previous_slip - slip);
      slip_distance = previous_x + f * (x - previous_x);
      v_at_transition = sim->particles().velocity_m_s[0].x();
    }
    previous_slip = slip;
    previous_x = x;
  }
  EXPECT_NEAR(slip_distance / (12.0 / 49.0 * v0 * v0 / (mu_s * g_m_s2)), 1.0, 0.01);
  EXPECT_NEAR(v_at_transition / (5.0 / 7.0 * v0), 1.0, 0.01);
  sim->step(3000);  // stick: the tangential spring holds, the sphere keeps rolling at 5/7 v0
  EXPECT_NEAR(sim->particles().velocity_m_s[0].x() / (5.0 / 7.0 * v0), 1.0, 0.01);
  EXPECT_LT(std::abs(slip_m_s(sim->particles())), 1e-3 * v0);
}

// Rolling friction (SRM12 eq. 20, docs/physics.md): torque μ_r R* |F_N| = μ_r r m g on a sphere
// rolling without slipping gives the deceleration a = μ_r r² m g / (I + m r²) = 5/7 μ_r g.
TEST(Friction, RollingFrictionDecelerationMatchesFormula) {
  const double mu_r = 0.1, v0 = 0.1;
  const Material m = custom_material(1.0, mu_r, 0, 0.5, 0.3, k_n, k_t);
  auto sim = sphere_on_plane(m, g_m_s2, time_step(m));
  sim->particles_mut().velocity_m_s[0] = Vec3(v0, 0, 0);
  sim->particles_mut().spin_rad_s[0] = Vec3(0, v0 / radius_m, 0);
  sim->step(500);  // let the tangential spring settle
  const double t0 = sim->time_s(), v_0 = sim->particles().velocity_m_s[0].x();
  sim->step(2000);
  const double t1 = sim->time_s(), v_1 = sim->particles().velocity_m_s[0].x();
  const double deceleration = (v_0 - v_1) / (t1 - t0);
  EXPECT_NEAR(deceleration / (5.0 / 7.0 * mu_r * g_m_s2), 1.0, 0.01);
  sim->step(20000);  // it stops and the cap keeps it from rolling back
  EXPECT_LT(std::abs(sim->particles().velocity_m_s[0].x()), 1e-4 * v0);
}

// On an incline θ (gravity tilted), rolling without slipping starts when the gravity torque about
// the contact point exceeds the rolling resistance: tan θ > μ_r R*/l_p ≈ μ_r.
TEST(Friction, InclineBelowRollingThresholdStaysAboveRolls) {
  const double mu_r = 0.1;
  const Material m = custom_material(1.0, mu_r, 0, 0.5, 0.3, k_n, k_t);
  const double theta_c = std::atan(mu_r);
  for (double factor : {0.5, 2.0}) {
    const double theta = factor * theta_c;
    auto sim = sphere_on_plane(m, g_m_s2, time_step(m), Vec3(std::sin(theta), 0, -std::cos(theta)));
    sim->step(2000);  // transient
    const double x0 = sim->particles().position_m[0].x(), t0 = sim->time_s();
    sim->step(4000);
    const double distance = sim->particles().position_m[0].x() - x0, duration = sim->time_s() - t0;
    // free rolling with resistance: a = 5/7 g (sin θ − μ_r cos θ)
    const double a_roll = 5.0 / 7.0 * g_m_s2 * (std::sin(theta) - mu_r * std::cos(theta));
    if (factor < 1) {
      // stays: the constant-torque model holds a grain only up to a creep of order dt
      // (docs/physics.md: v_creep ≈ (m r²/I) g sin θ dt / f = 2.5 g sin θ dt / f, f the one-step
      // cap fraction), and it does not accelerate
      const double creep_bound = 2.5 * g_m_s2 * std::sin(theta) * sim->config().dt_s / one_step_cap_fraction;
      EXPECT_LT(std::abs(distance / duration), 1.2 * creep_bound);
      EXPECT_LT(std::abs(sim->particles().velocity_m_s[0].x()), 1.2 * creep_bound);
      EXPECT_LT(std::abs(distance), 1e-2 * 0.5 * (5.0 / 7.0) * g_m_s2 * std::sin(theta) * duration * duration);
    } else {
      const double v0 = sim->particles().velocity_m_s[0].x();
      sim->step(1000);
      const double a = (sim->particles().velocity_m_s[0].x() - v0) / (1000 * sim->config().dt_s);
      EXPECT_NEAR(a / a_roll, 1.0, 0.01);
    }
  }
}

// Twisting friction (SRM12 eq. 21): constant torque μ_t r_c |F_N| about the normal, r_c² = r² − l_p²,
// decays a spin ω_z linearly at μ_t r_c m g / I and stops it without reversing.
TEST(Friction, TwistingFrictionDecaysSpinLinearly) {
  const double mu_t = 0.5, w0 = 20;
  const Material m = custom_material(1.0, 0, mu_t, 0.5, 0.3, k_n, k_t);
  auto sim = sphere_on_plane(m, g_m_s2, time_step(m));
  sim->particles_mut().spin_rad_s[0] = Vec3(0, 0, w0);
  sim->step(100);
  const double w_a = sim->particles().spin_rad_s[0].z(), t_a = sim->time_s();
  sim->step(1000);
  const double w_b = sim->particles().spin_rad_s[0].z(), t_b = sim->time_s();
  const double mass = sphere_mass_kg();
  const double overlap = radius_m - sim->particles().position_m[0].z();
  const double lever = radius_m - overlap;
  const double r_c = std::sqrt(radius_m * radius_m - lever * lever);
  const double rate = mu_t * r_c * mass * g_m_s2 / (0.4 * mass * radius_m * radius_m);
  EXPECT_NEAR((w_a - w_b) / (t_b - t_a) / rate, 1.0, 0.01);
  sim->step(static_cast<std::int64_t>(2 * w0 / rate / sim->config().dt_s));
  EXPECT_GE(sim->particles().spin_rad_s[0].z(), 0.0);
  EXPECT_LT(sim->particles().spin_rad_s[0].z(), 1e-6 * w0);
}

namespace {
/// A rolling model with a spring below its limit μ_r β_lim R*|F_N| holds a sphere on an incline
/// below tan θ = μ_r β_lim R*/l_p ≈ μ_r β_lim exactly (no creep of order dt); above it the limit
/// torque acts like the constant torque: a = 5/7 g (sin θ − μ_r β_lim cos θ).
void expect_held_below_and_rolling_above(RollingModel model, double limit_beta, const std::string& variant) {
  const double mu_r = 0.1;
  const Material m = custom_material(1.0, mu_r, 0, 0.5, 0.3, k_n, k_t);
  const double theta_c = std::atan(mu_r * limit_beta);
  for (double factor : {0.5, 0.9, 2.0}) {
    const double theta = factor * theta_c;
    auto sim = sphere_on_plane(m, g_m_s2, time_step(m), Vec3(std::sin(theta), 0, -std::cos(theta)), model);
    sim->step(3000);  // transient (the rolling spring takes up the load)
    EXPECT_NE(sim->variant().find("rolling=" + variant), std::string::npos) << sim->variant();
    const double x0 = sim->particles().position_m[0].x();
    sim->step(4000);
    const double distance = sim->particles().position_m[0].x() - x0;
    if (factor < 1) {
      EXPECT_LT(std::abs(distance), 1e-9) << "factor " << factor;  // held: no creep of order dt
    } else {
      const double v0 = sim->particles().velocity_m_s[0].x();
      sim->step(1000);
      const double a = (sim->particles().velocity_m_s[0].x() - v0) / (1000 * sim->config().dt_s);
      EXPECT_NEAR(a / (5.0 / 7.0 * g_m_s2 * (std::sin(theta) - mu_r * limit_beta * std::cos(theta))), 1.0, 0.01);
    }
  }
}
}  // namespace

// Spring–dashpot–slider rolling (Jiang 2015, Zhang 2017; docs/physics.md), β_lim = β = 0.5.
TEST(Friction, SpringDashpotSliderRollingHoldsBelowAndRollsAbove) {
  expect_held_below_and_rolling_above(RollingModel::spring_dashpot_slider, RollingSpringDashpotSlider::limit_beta,
                                      "sds");
}

// The paper's constant torque held at rest: the same threshold and rolling deceleration as SRM12
// eq. 20 (β_lim = 1, compare InclineBelowRollingThresholdStaysAboveRolls), without its creep.
TEST(Friction, HeldConstantTorqueHoldsBelowTheSrm12ThresholdAndRollsAbove) {
  EXPECT_EQ(RollingHeldConstantTorque::limit_beta, 1.0);
  expect_held_below_and_rolling_above(RollingModel::constant_torque_held, RollingHeldConstantTorque::limit_beta,
                                      "srm12-held");
}

// A gravel sphere (μ_r = 3) set down on a plane under 1e-3 m/s² comes to rest, and the energy
// ledger stops growing once it has. With a one-step cap of 1 it did not: the kinetic energy stayed
// at ~1.8e-16 J for good while the booked dissipation grew by ~2e-11 J/s (the period-2 mode of
// the capped torque with predicted spins and split kicks; see one_step_cap_fraction).
TEST(Friction, GravelSphereOnAPlaneComesToRest) {
  const double r = 0.015, g = 1e-3;
  Particles p;
  p.add_with_density(0, Vec3(0, 0, 0.9999 * r), r, 2500.0, 0, false);
  p.velocity_m_s[0] = Vec3(1e-4, 0, 0);
  Simulation sim(std::move(p), {material_by_name("gravel")}, open_config(1e-3, 3e-3));
  sim.add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
  sim.add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -g)));
  sim.step(20000);
  const double balance = sim.energies().balance();
  sim.step(40000);
  EXPECT_LT(sim.energies().kinetic(), 1e-20);
  EXPECT_NEAR(sim.energies().balance(), balance, 1e-13);
}

// A pair turning rigidly at ω does not slip: its contact-point velocity, taken with the drift's
// half-step velocities, vanishes with the half-step geometry; with the end-of-step geometry it is
// the spurious (dt/2) ω×(ω×d) (tangential part) that made a spinning rubble pile creep ∝ dt.
TEST(Friction, RigidlyTurningPairDoesNotSlipWithTheHalfStepGeometry) {
  const Vec3 omega(0, 0, 0.5);  // rad/s
  const double dt = 1e-2, r = radius_m;
  const Vec3 x_p_half(0.3, -0.1, 0.2), d_half = 1.999 * r * Vec3(1, 0, 1).normalized();
  const Vec3 x_q_half = x_p_half + d_half;
  const Vec3 v_p = omega.cross(x_p_half), v_q = omega.cross(x_q_half);  // rigid rotation at t_{n+1/2}
  const Vec3 d_end = d_half + 0.5 * dt * (v_q - v_p);                   // the drift's midpoint rule
  ContactGeometry g = sphere_contact_geometry(d_end, d_end.squaredNorm(), r, r, r / 2);
  set_half_step_geometry(g, d_end - 0.5 * dt * (v_q - v_p));
  const auto tangential = [](const Vec3& u, const Vec3& n) { return Vec3(u - u.dot(n) * n); };
  const Vec3 u_half = contact_velocity(g.normal_half, g.lever_p_half_m, g.lever_q_half_m, v_p, omega, v_q, omega);
  const Vec3 u_end = contact_velocity(g.normal, g.lever_p_m, g.lever_q_m, v_p, omega, v_q, omega);
  const double spurious = 0.5 * dt * tangential(omega.cross(omega.cross(d_half)), g.normal).norm();
  EXPECT_LT(tangential(u_half, g.normal).norm(), 1e-12 * spurious);
  EXPECT_NEAR(tangential(u_end, g.normal).norm(), spurious, 1e-3 * spurious);
}

// Smooth grains in a scene that has friction elsewhere (a gravel sphere): their contact is the
// normal part alone (the frictional kernel, whose μ = 0 parts would give zero, is skipped). An
// off-centre impact then turns neither sphere, and momentum is conserved.
TEST(Friction, FrictionlessPairInAFrictionalSceneExchangesNormalMomentumOnly) {
  const Material smooth = material_by_name("smooth");
  const Material gravel = material_by_name("gravel");
  const double r = radius_m, m = sphere_mass_kg();
  Particles p;
  p.add(1, Vec3(0, 0, 0), r, m, 0, false);
  p.add(2, Vec3(3 * r, 1.2 * r, 0), r, m, 0, false);  // meets sphere 1 off-centre
  p.add(3, Vec3(0, 0, 100 * r), r, m, 1, false);      // gravel, far away: the scene has friction
  p.velocity_m_s[1] = Vec3(-0.01, 0, 0);
  Simulation sim(std::move(p), {smooth, gravel}, open_config(contact_duration_s(smooth.k_n_kg_s2, 0.5 * m, 1.0) / 50));
  sim.step(4000);
  EXPECT_NE(sim.variant().find("tangential=spring"), std::string::npos) << sim.variant();
  const Particles& q = sim.particles();
  EXPECT_GT(q.velocity_m_s[0].norm(), 1e-4) << "the spheres met";
  EXPECT_EQ(q.spin_rad_s[0], Vec3::Zero());
  EXPECT_EQ(q.spin_rad_s[1], Vec3::Zero());
  EXPECT_NEAR((q.velocity_m_s[0] + q.velocity_m_s[1] - Vec3(-0.01, 0, 0)).norm(), 0.0, 1e-15);
}
