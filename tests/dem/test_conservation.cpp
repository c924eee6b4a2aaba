// Conservation laws, energy bookkeeping, stiffness and the stability guard.
#include <gtest/gtest.h>

#include <cmath>

#include "dem_scenes.hpp"
#include "tidepile/dem/analytic_cases.hpp"

using namespace tidepile;
using namespace tidepile::dem;
using namespace tidepile::dem::test;

namespace {

Vec3 linear_momentum(const Particles& p) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.mass_kg[i] * p.velocity_m_s[i];
  return sum;
}

Vec3 angular_momentum(const Particles& p) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    sum += p.mass_kg[i] * p.position_m[i].cross(p.velocity_m_s[i]) + p.inertia_kg_m2[i] * p.spin_rad_s[i];
  }
  return sum;
}

/// Scale against which momentum errors are relative: Σ |m v| and Σ |m x × v| + |I ω|.
double momentum_scale(const Particles& p) {
  double s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.mass_kg[i] * p.velocity_m_s[i].norm();
  return s;
}
double angular_scale(const Particles& p) {
  double s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    s += p.mass_kg[i] * p.position_m[i].cross(p.velocity_m_s[i]).norm() + p.inertia_kg_m2[i] * p.spin_rad_s[i].norm();
  }
  return s;
}

const Material elastic_smooth = custom_material(0, 0, 0, 1, 1, 83.3, 23.8);

double elastic_energy_error(double dt_s, double duration_s) {
  return oblique_elastic_energy_error(elastic_smooth, radius_m, density_kg_m3, dt_s, duration_s);
}

}  // namespace

// Leapfrog is second order: halving dt divides the energy error by ≈ 4.
TEST(Conservation, ElasticFrictionlessEnergyErrorIsSecondOrder) {
  const double t_c = contact_duration_s(83.3, sphere_mass_kg() / 2, 1.0);
  const double duration = 6 * t_c;
  const double e1 = elastic_energy_error(t_c / 20, duration);
  const double e2 = elastic_energy_error(t_c / 40, duration);
  const double e3 = elastic_energy_error(t_c / 80, duration);
  const double order_12 = std::log2(e1 / e2), order_23 = std::log2(e2 / e3);
  EXPECT_NEAR(order_12, 2.0, 0.2) << e1 << " " << e2 << " " << e3;
  EXPECT_NEAR(order_23, 2.0, 0.2) << e1 << " " << e2 << " " << e3;
  EXPECT_LT(e3, 1e-3);
}

// Pair forces are equal and opposite and torques balance the lever arms (l_p + l_q = |ρ|), so
// the kick–drift–kick steps conserve both momenta to rounding, with friction and damping too.
TEST(Conservation, LinearAndAngularMomentum) {
  for (const Material& m : {elastic_smooth, material_by_name("glass_beads"), material_by_name("gravel"),
                            custom_material(0.5, 0.2, 0.3, 0.6, 0.7, 83.3, 23.8)}) {
    Simulation sim(cluster(64, 3, 0.01), {m}, open_config(contact_duration_s(83.3, sphere_mass_kg() / 2, 1) / 50));
    const Vec3 p0 = linear_momentum(sim.particles()), l0 = angular_momentum(sim.particles());
    const double p_scale = momentum_scale(sim.particles()), l_scale = angular_scale(sim.particles());
    sim.step(3000);
    EXPECT_LT((linear_momentum(sim.particles()) - p0).norm() / p_scale, 1e-12) << m.name;
    EXPECT_LT((angular_momentum(sim.particles()) - l0).norm() / l_scale, 1e-12) << m.name;
    EXPECT_GT(sim.neighbour_stats().pair_contacts + sim.energies().dissipated_J, 0.0);
  }
}

// KE + springs + dissipated − external work stays constant: the ledger closes to the
// integration error, ≤ 1% of the energy turned over at dt = t_c/50 (docs/physics.md).
TEST(Conservation, EnergyBalanceClosesWithFrictionAndDamping) {
  for (const char* name : {"glass_beads", "gravel", "smooth"}) {
    const Material m = stiffened(material_by_name(name), 10);  // overlaps ≤ 2% of r at these speeds
    auto sim = settling_column(m, smallest_contact_duration_s(m) / 50, 2.6, 0.01);
    const double error = balance_error(*sim, 30000);
    EXPECT_LT(error, 1e-2) << name;
    EXPECT_GT(sim->energies().dissipated_J, 0.0) << name;
  }
  // the spring–dashpot–slider rolling model, whose rolling spring holds energy too
  const Material gravel = stiffened(material_by_name("gravel"), 10);
  auto sds =
      settling_column(gravel, smallest_contact_duration_s(gravel) / 50, 2.6, 0.01, RollingModel::spring_dashpot_slider);
  EXPECT_LT(balance_error(*sds, 30000), 1e-2);
  EXPECT_GT(sds->energies().spring_rolling_J, 0.0);
}

// Critical-speed limiter (SPEC §3, docs/physics.md): a decelerating grain slower than v_c is
// stopped; a grain at rest that the forces start to move is not held back; off by default.
TEST(CriticalSpeed, StopsOnlyDeceleratingSlowGrains) {
  const double v_c = 1e-6;
  for (const bool decelerating : {true, false}) {
    Particles p;
    const std::size_t i = p.add(1, Vec3(0, 0, 0), radius_m, sphere_mass_kg(), 0, false);
    p.velocity_m_s[i] = Vec3(0, 0, decelerating ? 0.5e-6 : 0.0);
    SimulationConfig config = open_config(1e-3);
    config.critical_speed_m_s = v_c;
    Simulation sim(std::move(p), {elastic_smooth}, config);
    sim.add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -1e-4)));
    sim.step(1);
    if (decelerating) {
      EXPECT_EQ(sim.particles().velocity_m_s[0].z(), 0.0);
    } else {
      EXPECT_LT(sim.particles().velocity_m_s[0].z(), 0.0);  // falling from rest is not held
    }
  }
  Particles p;
  p.add(1, Vec3(0, 0, 0), radius_m, sphere_mass_kg(), 0, false);
  p.velocity_m_s[0] = Vec3(0, 0, 0.5e-6);
  Simulation off(std::move(p), {elastic_smooth}, open_config(1e-3));
  off.add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -1e-4)));
  off.step(1);
  EXPECT_NE(off.particles().velocity_m_s[0].z(), 0.0);
}

// A frictionless pair (μ_s = 0) in a scene whose other material has friction, so the tangential
// part is compiled in and its slider acts at a limit of zero: the ledger must book no slider
// loss. (Booking ½k_t(|S_trial|² − |S|²) charged ½k_t|u_t dt|² every step: with ε_n = 1 the
// "dissipated" work then grew without bound while the energy was conserved.)
TEST(Conservation, FrictionlessContactInAFrictionalSceneBooksNoSliderLoss) {
  const Material frictionless = custom_material(0, 0, 0, 1, 1, 83.3, 23.8);
  Particles p;
  p.add(1, Vec3(0, 0, 0.999 * radius_m), radius_m, sphere_mass_kg(), 0, false);
  p.velocity_m_s[0] = Vec3(0.02, 0, 0);                          // sliding along the plane
  p.add(2, Vec3(1, 1, 1), radius_m, sphere_mass_kg(), 1, true);  // a frictional grain far away
  auto sim = std::make_unique<Simulation>(std::move(p), std::vector<Material>{frictionless, material_by_name("gravel")},
                                          open_config(contact_duration_s(83.3, sphere_mass_kg(), 1.0) / 50));
  sim->add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
  sim->add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -1e-2)));
  sim->step(20000);
  EXPECT_NE(sim->variant().find("tangential=spring"), std::string::npos);
  const Energies e = sim->energies();
  EXPECT_LT(std::abs(e.dissipated_J), 1e-12 * e.kinetic_translational_J) << e.dissipated_J;
  EXPECT_NEAR(sim->particles().velocity_m_s[0].x(), 0.02, 1e-12);  // no friction acted
}
