// Stiff cases of the numerical-quality study (issue 11): springs 10² and 10⁴ times stiffer than
// glass beads, at 0.5×, 1× and 2× the time step tidepile-params recommends (dem::analyse_contacts),
// and beyond the leapfrog limit it reports. Documented in docs/numerics.md ("Stiff cases").
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../dem/dem_scenes.hpp"
#include "tidepile/dem/timestep.hpp"

using namespace tidepile;
using namespace tidepile::dem;
using namespace tidepile::dem::test;

namespace {

constexpr double column_gravity_m_s2 = 1.0;
constexpr double column_spacing = 2.42;  ///< × r: the layers touch at once, so contacts are loaded hard

/// What tidepile-params reports for the settling column's grains (radii 0.8–1.2 r) of material m.
ContactReport column_report(const Material& m) {
  GrainScale scale;
  scale.material = m;
  scale.radius_min_m = 0.8 * radius_m;
  scale.radius_max_m = 1.2 * radius_m;
  scale.density_kg_m3 = density_kg_m3;
  scale.gravity_m_s2 = column_gravity_m_s2;
  return analyse_contacts(scale);
}

bool mentions(const std::vector<std::string>& problems, const std::string& what) {
  for (const auto& p : problems)
    if (p.find(what) != std::string::npos) return true;
  return false;
}

}  // namespace

// From half to twice the recommended step the run is stable, the step passes the checks, and the
// ledger error shrinks with dt. The scene's forces are not smooth (Coulomb slider, constant
// friction torques switching on and off), so leapfrog's second order (measured 2.00 on the elastic
// frictionless case, Conservation.ElasticFrictionlessEnergyErrorIsSecondOrder) does not hold here;
// the documented bound is 1 % at the recommended step, and at most first order in dt about it
// (measured: 0.31, 0.61, 1.26 % at k_n x 10², 1.6e-6, 7.3e-5, 1.8e-4 at x 10⁴; docs/numerics.md).
TEST(StiffCases, StableFromHalfToTwiceTheRecommendedStepWithTheLedgerErrorShrinkingWithDt) {
  for (const double factor : {1e2, 1e4}) {
    const Material stiff = stiffened(material_by_name("glass_beads"), factor);
    const ContactReport report = column_report(stiff);
    const double simulated_s = 20000 * report.dt_recommended_s;
    std::vector<double> errors;
    const std::vector<double> multiples{0.5, 1.0, 2.0};
    for (const double multiple : multiples) {
      const double dt = multiple * report.dt_recommended_s;
      EXPECT_TRUE(check_timestep(report, dt, 1.0).empty()) << factor << " " << multiple;
      auto sim = settling_column(stiff, dt, column_spacing, column_gravity_m_s2);
      errors.push_back(balance_error(*sim, static_cast<std::int64_t>(std::llround(simulated_s / dt))));
      EXPECT_GT(sim->energies().dissipated_J, 0.0);
    }
    for (std::size_t k = 0; k < multiples.size(); ++k)
      EXPECT_LT(errors[k], 1e-2 * multiples[k]) << "k_n x " << factor << ", dt x " << multiples[k];
    EXPECT_LT(errors[0], errors[1]) << "k_n x " << factor;
    EXPECT_LT(errors[1], errors[2]) << "k_n x " << factor;
  }
}

// At twice the leapfrog limit of the stiffest contact, tidepile-params' check refuses the step,
// and a run forced through anyway is stopped by the guard, which names the cause.
TEST(StiffCases, TwiceTheLeapfrogLimitIsRefusedAndStoppedByTheGuard) {
  for (const double factor : {1e2, 1e4}) {
    const Material stiff = stiffened(material_by_name("glass_beads"), factor);
    const ContactReport report = column_report(stiff);
    const double dt = 2 * report.dt_stability_s;
    EXPECT_TRUE(mentions(check_timestep(report, dt, 1.0), "leapfrog stability limit")) << factor;
    auto unstable = settling_column(stiff, dt, column_spacing, column_gravity_m_s2);
    try {
      unstable->step(5000);
      FAIL() << "the guard did not stop the run (k_n x " << factor << ")";
    } catch (const NumericalError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("DEM stability guard at step"), std::string::npos) << message;
      EXPECT_NE(message.find("time step is too large for k_n"), std::string::npos) << message;
      EXPECT_EQ(e.code(), ExitCode::bad_input);
    }
  }
}

// With a time step that resolves the contact (t_c/30), an impact too fast for k_n (elastic peak
// overlap v sqrt(μ/k_n) = 10 % of the radius, beyond the 5 % limit) stops the run too, and the
// guard names that cause, not the time step.
TEST(StiffCases, AnImpactTooFastForKnIsStoppedWithThatCause) {
  const Material glass = material_by_name("glass_beads");
  const double mu = sphere_mass_kg() / 2;
  const double speed = 0.1 * radius_m * std::sqrt(glass.k_n_kg_s2 / mu);  // closing speed, m/s
  Particles p;
  p.add(1, Vec3(-1.2 * radius_m, 0, 0), radius_m, sphere_mass_kg(), 0, false);
  p.add(2, Vec3(1.2 * radius_m, 0, 0), radius_m, sphere_mass_kg(), 0, false);
  p.velocity_m_s[0] = Vec3(speed / 2, 0, 0);
  p.velocity_m_s[1] = Vec3(-speed / 2, 0, 0);
  SimulationConfig config = open_config(contact_duration_s(glass.k_n_kg_s2, mu, glass.eps_n) / 30);
  config.guard_interval_steps = 1;
  Simulation sim(std::move(p), {glass}, config);
  try {
    sim.step(2000);
    FAIL() << "the guard did not stop the run";
  } catch (const NumericalError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("an impact faster than k_n holds"), std::string::npos) << message;
    EXPECT_EQ(message.find("time step is too large"), std::string::npos) << message;
  }
}
