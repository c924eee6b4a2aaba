// dem::SelfGravity: the pair rule against Newton and Gauss, a two-body orbit against Kepler's
// analytic solution, the tree against direct summation, thread-count independence.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "tidepile/body/kepler.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/rng.hpp"
#include "tidepile/dem/material.hpp"
#include "tidepile/dem/self_gravity.hpp"
#include "tidepile/dem/simulation.hpp"

using namespace tidepile;

namespace {

constexpr double G = 6.67430e-11;

dem::SelfGravityOptions direct() { return {G, dem::GravityMethod::direct, 0.5, 8}; }
dem::SelfGravityOptions tree(double theta) { return {G, dem::GravityMethod::tree, theta, 8}; }

struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> m, s;
};

/// Random spheres in a box, masses and radii varying by 2 (some overlap: exercises the inside rule).
Cloud random_cloud(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  Cloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.x.emplace_back(rng.uniform(-100, 100), rng.uniform(-70, 70), rng.uniform(-50, 50));
    c.m.push_back(rng.uniform(1e6, 2e6));
    c.s.push_back(rng.uniform(2, 4));
  }
  return c;
}

}  // namespace

TEST(SelfGravity, PairRuleIsNewtonOutsideAndUniformSphereInside) {
  const double m = 3e9, s = 5.0, big_r = 2 * s;
  for (const double r : {0.25 * big_r, 0.5 * big_r, big_r, 1.5 * big_r, 10 * big_r}) {
    const std::vector<Vec3> x{Vec3::Zero(), Vec3(r, 0, 0)};
    const std::vector<double> mass{m, m}, radius{s, s};
    const auto a = dem::self_gravity_accelerations(x, mass, radius, direct());
    // Newton outside contact; Gauss's law inside a uniform sphere of radius R = s_i + s_j.
    const double expected = r >= big_r ? G * m / (r * r) : G * m * r / (big_r * big_r * big_r);
    EXPECT_NEAR(a[0].x(), expected, 1e-14 * expected) << r;
    EXPECT_NEAR(a[1].x(), -expected, 1e-14 * expected) << r;
    EXPECT_EQ(a[0].y(), 0.0);
    const double u = dem::self_gravity_potential_J(x, mass, radius, G);
    const double u_expected =
        r >= big_r ? -G * m * m / r : -G * m * m * (3 * big_r * big_r - r * r) / (2 * std::pow(big_r, 3));
    EXPECT_NEAR(u, u_expected, 1e-14 * std::abs(u_expected)) << r;
  }
  // Coincident centres: finite (zero) force, the potential's minimum −3Gm²/(2R).
  const std::vector<Vec3> x{Vec3::Zero(), Vec3::Zero()};
  const auto a = dem::self_gravity_accelerations(x, std::vector<double>{m, m}, std::vector<double>{s, s}, direct());
  EXPECT_EQ(a[0].norm(), 0.0);
}

TEST(SelfGravity, TwoSpheresFollowTheAnalyticKeplerOrbit) {
  // Two spheres on an ellipse (e = 0.5) of the relative motion, GM = G(m1 + m2); never touching.
  const double m1 = 2e10, m2 = 1e10, rp = 200.0, gm = G * (m1 + m2);
  const double vp = std::sqrt(gm * (1 + 0.5) / rp);  // vis-viva at perigee for e = 0.5
  const body::KeplerOrbit orbit(gm, rp, vp);
  const double period = 2 * pi * std::sqrt(std::pow(orbit.semi_major_axis_m(), 3) / gm);
  dem::Particles p;
  const double f1 = m2 / (m1 + m2), f2 = m1 / (m1 + m2);  // barycentric shares
  p.add(0, Vec3(-f1 * rp, 0, 0), 5.0, m1, 0, false);
  p.add(1, Vec3(f2 * rp, 0, 0), 5.0, m2, 0, false);
  p.velocity_m_s[0] = Vec3(0, -f1 * vp, 0);
  p.velocity_m_s[1] = Vec3(0, f2 * vp, 0);
  dem::SimulationConfig config;
  config.dt_s = period / 10000;
  config.skin_m = 1.0;
  dem::Simulation sim(std::move(p), {dem::material_by_name("gravel")}, config);
  sim.add_force_term(std::make_unique<dem::SelfGravity>(std::vector<double>{5.0, 5.0}, direct()));
  const auto potential = [&] {
    return dem::self_gravity_potential_J(sim.particles().position_m, sim.particles().mass_kg,
                                         std::vector<double>{5.0, 5.0}, G);
  };
  const double u0 = potential();
  double worst = 0, worst_energy = 0;
  for (int k = 1; k <= 20; ++k) {
    sim.step(500);
    const Vec3 relative = sim.particles().position_m[1] - sim.particles().position_m[0];
    worst = std::max(worst, (relative - orbit.state_at(sim.time_s()).position_m).norm() / rp);
    // The work booked for the force term is minus the change of the pair potential (force = −∇U).
    worst_energy = std::max(worst_energy, std::abs(sim.energies().external_work_J + potential() - u0) / std::abs(u0));
  }
  std::printf("work + delta U: %.2e of |U|\n", worst_energy);
  EXPECT_LT(worst_energy, 1e-6);
  // Leapfrog: second order (measured 1.4e-4 at 5000 steps per orbit, 3.6e-5 expected at 10000).
  std::printf("two-body orbit: max |r - r_Kepler| / r_p = %.2e\n", worst);
  EXPECT_LT(worst, 5e-5);
}

TEST(SelfGravity, TreeAgreesWithDirectSummationWithinItsStatedError) {
  const Cloud c = random_cloud(3000, 7);
  const auto exact = dem::self_gravity_accelerations(c.x, c.m, c.s, direct());
  double scale = 0;  // rms |a| over the cloud
  for (const Vec3& a : exact) scale += a.squaredNorm() / static_cast<double>(exact.size());
  scale = std::sqrt(scale);
  // Stated error (docs/reshape.md): max |Δa_i| / rms|a| and rms of |Δa_i|/|a_i|.
  struct Bound {
    double theta, max_of_rms, rms_relative;
  };
  for (const auto& [theta, max_bound, rms_bound] : std::vector<Bound>{{0.5, 1.5e-2, 6e-3}, {0.2, 1e-3, 5e-4}}) {
    const auto approx = dem::self_gravity_accelerations(c.x, c.m, c.s, tree(theta));
    double worst = 0, sum2 = 0;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      worst = std::max(worst, (approx[i] - exact[i]).norm() / scale);
      sum2 += (approx[i] - exact[i]).squaredNorm() / exact[i].squaredNorm();
    }
    const double rms = std::sqrt(sum2 / static_cast<double>(c.x.size()));
    EXPECT_LT(worst, max_bound) << "theta " << theta;
    EXPECT_LT(rms, rms_bound) << "theta " << theta;
    std::printf("theta %.2f: max |da|/rms|a| %.2e, rms |da|/|a| %.2e\n", theta, worst, rms);
  }
}

TEST(SelfGravity, SameBitsForOneAndTwoThreads) {
  const Cloud c = random_cloud(1500, 11);
  for (const auto& options : {direct(), tree(0.5)}) {
    omp_set_num_threads(1);
    const auto one = dem::self_gravity_accelerations(c.x, c.m, c.s, options);
    omp_set_num_threads(2);
    const auto two = dem::self_gravity_accelerations(c.x, c.m, c.s, options);
    for (std::size_t i = 0; i < c.x.size(); ++i) ASSERT_EQ(one[i], two[i]) << i;
  }
  omp_set_num_threads(1);
}

TEST(SelfGravity, TreeRefusesAnOpeningAngleOutsideItsRange) {
  EXPECT_THROW(dem::SelfGravity({1.0}, tree(2.0)), InputError);
  EXPECT_THROW((void)dem::gravity_method_from_name("fmm"), InputError);
}

namespace {

/// The cloud turned rigidly by R about the origin (its velocities as for a rigid spin ω: v = ω × x).
std::vector<Vec3> turned(const std::vector<Vec3>& x, const Mat3& r) {
  std::vector<Vec3> out;
  for (const Vec3& p : x) out.push_back(r * p);
  return out;
}

/// Forces of the term on every particle for the given state at the given step.
std::vector<Vec3> forces(const dem::SelfGravity& term, const Cloud& c, const std::vector<Vec3>& x,
                         const std::vector<Vec3>& v, std::int64_t step, double dt) {
  std::vector<int> all(x.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<Vec3> f(x.size(), Vec3::Zero());
  term.add_forces({static_cast<double>(step) * dt, step, x, v, c.m, all}, f);
  return f;
}

double rms(const std::vector<Vec3>& a) {
  double sum = 0;
  for (const Vec3& v : a) sum += v.squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

}  // namespace

// Between exact evaluations the accelerations are turned with the pile's rigid rotation: for a
// cloud that does rotate rigidly, the turned field is the exact field of the turned cloud (to
// rounding), and the prediction error measured at the next exact evaluation is at rounding level.
TEST(SelfGravity, RefreshedFieldTurnedWithARigidRotationIsExact) {
  const Cloud c = random_cloud(400, 5);
  const Vec3 spin(1e-4, -2e-5, 3e-4);  // rad/s
  std::vector<Vec3> v;
  for (const Vec3& p : c.x) v.push_back(spin.cross(p));  // centre of mass near 0: ω from I⁻¹L is ω
  dem::SelfGravityOptions options = direct();
  options.refresh_interval = 10;
  const dem::SelfGravity term(c.s, options);
  const double dt = 20;
  (void)forces(term, c, c.x, v, 0, dt);  // exact evaluation at step 0
  for (const std::int64_t step : {3, 9}) {
    const Mat3 r =
        Eigen::AngleAxisd(spin.norm() * static_cast<double>(step) * dt, spin.normalized()).toRotationMatrix();
    const std::vector<Vec3> x = turned(c.x, r);
    const auto predicted = forces(term, c, x, turned(v, r), step, dt);
    const auto exact = dem::self_gravity_accelerations(x, c.m, c.s, direct());
    double worst = 0;
    std::vector<Vec3> exact_force;
    for (std::size_t i = 0; i < x.size(); ++i) exact_force.push_back(c.m[i] * exact[i]);
    for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, (predicted[i] - exact_force[i]).norm());
    EXPECT_LT(worst / rms(exact_force), 1e-12) << step;  // rounding (measured 4e-15)
  }
  EXPECT_EQ(term.max_prediction_error(), 0.0);  // no exact evaluation since step 0
}

// A cloud that deforms between evaluations: the error the term reports at its next exact
// evaluation is the one computed independently from the old field turned and the new field.
TEST(SelfGravity, RefreshReportsThePredictionErrorOfADeformingCloud) {
  const Cloud c = random_cloud(300, 9);
  const std::vector<Vec3> v(c.x.size(), Vec3::Zero());  // no rotation: the turn is the identity
  dem::SelfGravityOptions options = direct();
  options.refresh_interval = 4;
  const dem::SelfGravity term(c.s, options);
  (void)forces(term, c, c.x, v, 0, 1.0);
  Rng rng(3);
  std::vector<Vec3> moved = c.x;
  for (Vec3& p : moved) p += Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  (void)forces(term, c, moved, v, 4, 1.0);  // due: exact again, the error measured
  const auto before = dem::self_gravity_accelerations(c.x, c.m, c.s, direct());
  const auto after = dem::self_gravity_accelerations(moved, c.m, c.s, direct());
  double worst = 0;
  for (std::size_t i = 0; i < after.size(); ++i) worst = std::max(worst, (before[i] - after[i]).norm());
  EXPECT_NEAR(term.max_prediction_error(), worst / rms(after), 1e-12 * worst / rms(after));
  EXPECT_GT(term.max_prediction_error(), 1e-3);
}
