// libs/reshape: a small spinning rubble pile settled in isolation keeps its shape factor and
// angular momentum over an encounter-length run; the tide against the linear tidal field; the
// Roche limits of paper Table 2.
#include <gtest/gtest.h>

#include <cmath>

#include "tidepile/body/ellipsoid.hpp"
#include "tidepile/body/flyby.hpp"
#include "tidepile/body/mass_properties.hpp"
#include "tidepile/body/packing.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/dem/self_gravity.hpp"
#include "tidepile/reshape/diagnostics.hpp"
#include "tidepile/reshape/reshape_run.hpp"
#include "tidepile/reshape/rigid_companion.hpp"

using namespace tidepile;

namespace {

constexpr double G = gravitational_constant_m3_kg_s2;
constexpr double planet_gm = 3.986004418e14;

/// ~150 equal spheres (radius ~10 m, the paper's boulder scale) close packed in a 1.4:1:0.8
/// ellipsoid of equivalent radius 60 m, bulk density 2400 kg/m³, in its body frame.
struct SmallPile {
  dem::Particles boulders;
  double equivalent_radius_m = 60, semi_major_m = 0;
};

SmallPile small_pile() {
  const auto shape = body::Ellipsoid::from_ratios(Vec3(1.4, 1.0, 0.8), 60.0);
  auto fill = body::lattice_fill_to_count(shape, body::Lattice::hcp, 150);
  const VecX mass = body::sphere_masses(fill.spheres, 2400.0 * shape.volume_m3());
  const body::SphereSet spheres = body::to_body_frame(fill.spheres, body::mass_properties(fill.spheres, mass));
  SmallPile pile;
  pile.semi_major_m = shape.semi_axes_m.x();
  for (Eigen::Index i = 0; i < spheres.size(); ++i)
    pile.boulders.add(i, spheres.centre_m.row(i).transpose(), spheres.radius_m(i), mass(i), 0, false);
  return pile;
}

double spin_rate() { return 2 * pi / (30.4 * seconds_per_hour); }

struct Settled {
  std::unique_ptr<dem::Simulation> sim;
  reshape::SettleResult result;
  reshape::ContactChoice contacts;
};

Settled settled_pile(const std::string& material, double spin_rad_s) {
  SmallPile pile = small_pile();
  Settled s;
  s.contacts = reshape::choose_contacts(dem::material_by_name(material), pile.boulders, pile.equivalent_radius_m,
                                        pile.semi_major_m, spin_rad_s, 0.005, 30, G);
  reshape::spin_up(pile.boulders, Vec3(0, 0, spin_rad_s));
  dem::SimulationConfig config;
  config.dt_s = s.contacts.dt_s;
  config.skin_m = 0.5;
  const std::vector<double> radii = pile.boulders.radius_m;
  s.sim = std::make_unique<dem::Simulation>(std::move(pile.boulders), std::vector{s.contacts.material}, config);
  s.sim->add_force_term(std::make_unique<dem::SelfGravity>(radii, dem::SelfGravityOptions{G}));
  s.result = reshape::settle(*s.sim, {3000, 20000, 500, 1e-5, 3});
  return s;
}

/// Largest |σ/σ₀ − 1| and |L − L₀|/|L₀| over an encounter-length run in isolation after settling.
struct Drift {
  double sigma = 0, angular_momentum = 0;
};
Drift isolated_drift(Settled& s, double duration_s) {
  const reshape::PileState start = reshape::pile_state(s.sim->particles());
  const auto chunk = static_cast<std::int64_t>(500 / s.sim->config().dt_s);
  const double t_end = s.sim->time_s() + duration_s;
  Drift d;
  while (s.sim->time_s() < t_end) {
    s.sim->step(chunk);
    const reshape::PileState now = reshape::pile_state(s.sim->particles());
    d.sigma = std::max(d.sigma, std::abs(now.shape_factor / start.shape_factor - 1));
    d.angular_momentum =
        std::max(d.angular_momentum, (now.angular_momentum_kg_m2_s - start.angular_momentum_kg_m2_s).norm() /
                                         start.angular_momentum_kg_m2_s.norm());
  }
  return d;
}

constexpr double encounter_s = 26000;  // 18 R_E -> perigee 5.6 R_E -> 18 R_E at 8.4 km/s

}  // namespace

TEST(Pile, SettledSpinningPileKeepsSigmaAndAngularMomentumOverAnEncounterLengthRun) {
  Settled s = settled_pile("gravel", spin_rate());
  ASSERT_TRUE(s.result.steady) << "not steady after " << s.sim->time_s() << " s";
  // Isolation: angular momentum is conserved (pair forces equal and opposite, central gravity).
  EXPECT_LT(s.result.angular_momentum_drift_relative, 1e-10);
  // Settling compresses the pile; with L conserved about the short axis, ω₁/ω₀ = I₃(0)/I₃(settled).
  const reshape::PileState start = reshape::pile_state(s.sim->particles());
  const double i3_ratio = s.result.samples.front().principal_moments_kg_m2.z() / start.principal_moments_kg_m2.z();
  EXPECT_NEAR(start.omega_rad_s.norm() / spin_rate(), i3_ratio, 1e-4);
  const Drift d = isolated_drift(s, encounter_s);
  std::printf("spinning: drift over %.0f s: dsigma/sigma %.2e, dL/L %.2e\n", encounter_s, d.sigma, d.angular_momentum);
  // Stated bound 5e-6 (measured 2.3e-6; 1.9e-5, proportional to dt, while the tangential spring
  // advanced with the end-of-step geometry: docs/physics.md); it sets the floor under which
  // delta sigma / sigma is not resolved (docs/reshape.md).
  EXPECT_LT(d.sigma, 5e-6);
  EXPECT_LT(d.angular_momentum, 1e-10);
  // The overlap criterion of the contact choice holds in the settled pile (< 1% of a radius).
  EXPECT_LT(reshape::max_overlap_fraction(s.sim->particles()), 0.01);
  EXPECT_NEAR(s.contacts.overlap_static_estimate, 0.005, 1e-12);
}

TEST(Pile, SettledPileWithoutSpinHasNoShapeDrift) {
  Settled s = settled_pile("gravel", 1e-12);
  ASSERT_TRUE(s.result.steady);
  const Drift d = isolated_drift(s, encounter_s);
  std::printf("not spinning: drift over %.0f s: dsigma/sigma %.2e\n", encounter_s, d.sigma);
  EXPECT_LT(d.sigma, 2e-6);  // measured 8.5e-7
}

TEST(Pile, TideIsTheLinearTidalFieldWithZeroNetForce) {
  const double rp = 5.6 * 6371e3;
  reshape::PlanetTide tide(planet_gm, rp, 8400.0);
  tide.arm({0.0, 0.0, Mat3::Identity()});  // perigee now; the planet at −x (SPC, sim axes = SPC)
  const std::vector<Vec3> x{Vec3(-10, 0, 0), Vec3(10, 0, 0), Vec3(0, 10, 0), Vec3(0, -10, 0)};
  const std::vector<double> m{1e7, 1e7, 1e7, 1e7};
  const std::vector<int> moving{0, 1, 2, 3};
  std::vector<Vec3> f(4, Vec3::Zero());
  tide.add_forces({0.0, 0, x, x, m, moving}, f);
  // Linear tide (Murray & Dermott §4.2): a = GM/d³ (3 (x·d̂) d̂ − x), d̂ toward the planet (−x here).
  const double k = planet_gm / (rp * rp * rp);
  const Vec3 d_hat(-1, 0, 0);
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3 expected = k * (3 * x[i].dot(d_hat) * d_hat - x[i]);
    EXPECT_LT((f[i] / m[i] - expected).norm(), 1e-5 * expected.norm()) << i;
  }
  // Zero up to the rounding of the planet's full field (m GM/d², from which the tide is a difference).
  EXPECT_LT((f[0] + f[1] + f[2] + f[3]).norm(), 1e-15 * m[0] * planet_gm / (rp * rp));
  EXPECT_NEAR(tide.planet_position_sim_m(0.0).x(), -rp, 1e-6);
}

TEST(Pile, FluidRocheLimitsOfPaperTable2) {
  const double planet_density = 3 * planet_gm / (4 * pi * G * std::pow(6371e3, 3));
  const std::vector<std::pair<double, double>> table{{2400, 3.22}, {2000, 3.42}, {1500, 3.77},
                                                     {1000, 4.31}, {500, 5.43},  {100, 9.29}};
  for (const auto& [rho, d] : table)
    EXPECT_NEAR(reshape::fluid_roche_limit_planet_radii(planet_density, rho), d, 0.006);
}

TEST(Pile, RearrangementIgnoresRigidMotionAndSeesASwap) {
  SmallPile pile = small_pile();
  const std::vector<Vec3> start = pile.boulders.position_m;
  const Mat3 r = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<Vec3> moved;
  for (const Vec3& x : start) moved.push_back(r * x + Vec3(5, -3, 2));
  EXPECT_LT(reshape::rearrangement(start, moved, pile.boulders).max_relative_over_radius, 1e-9);
  moved[0] += Vec3(0, 0, pile.boulders.radius_m[0]);  // one boulder moved by one radius
  const auto re = reshape::rearrangement(start, moved, pile.boulders);
  EXPECT_GT(re.max_relative_over_radius, 0.8);
  EXPECT_GE(re.beyond_tenth_radius, 1);
}

namespace {

struct CompanionCheck {
  double flyby_change = 0;  ///< the rigid flyby's P_end/P_start − 1
  reshape::RigidCompanion companion;
};

/// The companion started from the rigid flyby's own start state (found by its spin shooting, so
/// that the body meets `perigee_attitude` at perigee) at 4.0 R_E.
CompanionCheck companion_from_flyby_start(const Quat& perigee_attitude) {
  SmallPile pile = small_pile();
  const reshape::PileState rest = reshape::pile_state(pile.boulders);
  const Mat3 axes = rest.principal_axes;  // no spin yet: the companion's third axis may flip, see below
  MatN3 position(static_cast<Eigen::Index>(pile.boulders.size()), 3);
  VecX mass(position.rows());
  for (std::size_t i = 0; i < pile.boulders.size(); ++i) {
    position.row(static_cast<Eigen::Index>(i)) = (axes.transpose() * (pile.boulders.position_m[i] - rest.centre_m));
    mass(static_cast<Eigen::Index>(i)) = pile.boulders.mass_kg[i];
  }
  const Mat3 inertia = rest.principal_moments_kg_m2.asDiagonal();
  const body::RigidBody rigid(position, mass, inertia, planet_gm, body::TorqueModel::spheres);
  body::FlybyConfig c;
  c.perigee_distance_m = 4.0 * 6371e3, c.perigee_speed_m_s = 8400;
  c.start_distance_m = c.end_distance_m = 18 * 6371e3;
  c.perigee_attitude = perigee_attitude;
  c.spin_omega_body_rad_s = Vec3(0, 0, spin_rate());
  c.spin_epoch = body::SpinEpoch::start;
  c.cadence_s = 1000;
  const body::FlybyRecord record = body::run_flyby(rigid, position.topRows(3), c);
  const Quat start_attitude(record.quaternion(0, 0), record.quaternion(0, 1), record.quaternion(0, 2),
                            record.quaternion(0, 3));
  const Vec3 omega_start = record.omega_rad_s.row(0).transpose();
  const Vec3 omega_end = record.omega_rad_s.bottomRows(1).transpose();
  reshape::spin_up(pile.boulders, axes * omega_start);
  EXPECT_TRUE(reshape::pile_body_axes(pile.boulders).isApprox(axes, 1e-12));  // z along L: no flip
  return {omega_start.norm() / omega_end.norm() - 1,
          reshape::rigid_companion(pile.boulders, start_attitude.toRotationMatrix() * axes.transpose(),
                                   body::KeplerOrbit(planet_gm, c.perigee_distance_m, c.perigee_speed_m_s), planet_gm,
                                   record.start_time_s, record.end_time_s, c.perigee_attitude, c.rtol)};
}

}  // namespace

/// A check of the companion's frames against the independent flyby driver: from the flyby's start
/// state it meets the perigee attitude and changes the spin as the flyby does.
TEST(Pile, RigidCompanionFromTheFlybysStartMeetsItsPerigeeAttitudeAndSpinChange) {
  const Quat skewed = body::perigee_attitude(body::fiducial_geometry(2)) * Quat(Eigen::AngleAxisd(0.35, Vec3::UnitZ()));
  const CompanionCheck check = companion_from_flyby_start(skewed);
  EXPECT_GT(std::abs(check.flyby_change), 1e-3);  // the torque does change the spin here
  EXPECT_NEAR(check.companion.spin_period_change, check.flyby_change, 1e-8);
  EXPECT_LT(check.companion.perigee_attitude_offset_rad, 1e-7);
}

/// The stage's start orientation: from it the pile flown rigid meets the fiducial attitude at
/// perigee. With a principal axis towards the planet there (every fiducial trajectory) the
/// encounter is symmetric under time reversal about perigee, so the rigid body ends with the spin
/// it started with; the torque-free back-rotation misses the attitude by degrees.
TEST(Pile, RigidStartMeetsTheFiducialAttitudeAndTheRigidBodyEndsWithItsStartSpin) {
  SmallPile pile = small_pile();
  reshape::spin_up(pile.boulders, Vec3(0, 0, spin_rate()));
  body::FlybyConfig orbit;
  orbit.perigee_distance_m = 4.0 * 6371e3, orbit.perigee_speed_m_s = 8400;
  orbit.start_distance_m = orbit.end_distance_m = 18 * 6371e3;
  orbit.perigee_attitude = body::perigee_attitude(body::fiducial_geometry(2));
  const body::KeplerOrbit kepler(planet_gm, orbit.perigee_distance_m, orbit.perigee_speed_m_s);
  const double t_start = -kepler.time_to_distance_s(orbit.start_distance_m);
  const double t_end = kepler.time_to_distance_s(orbit.end_distance_m);
  const auto fly = [&](const Mat3& sim_to_spc) {
    return reshape::rigid_companion(pile.boulders, sim_to_spc, kepler, planet_gm, t_start, t_end,
                                    orbit.perigee_attitude, orbit.rtol);
  };
  const reshape::RigidCompanion rigid = fly(reshape::rigid_start_orientation(pile.boulders, orbit, planet_gm));
  EXPECT_LT(rigid.perigee_attitude_offset_rad, 1e-7);
  EXPECT_LT(std::abs(rigid.spin_period_change), 1e-7);
  const Mat3 axes = reshape::pile_body_axes(pile.boulders);
  const Mat3 torque_free = orbit.perigee_attitude.toRotationMatrix() *
                           Eigen::AngleAxisd(spin_rate() * t_start, Vec3::UnitZ()).toRotationMatrix() *
                           axes.transpose();
  const reshape::RigidCompanion missed = fly(torque_free);
  EXPECT_GT(missed.perigee_attitude_offset_rad, 1.0 * pi / 180);
  EXPECT_GT(std::abs(missed.spin_period_change), 1e-3);
}

TEST(Pile, InternalKineticEnergyIsTheTotalLessTheRigidMotions) {
  SmallPile pile = small_pile();
  reshape::spin_up(pile.boulders, Vec3(0, 0, spin_rate()));
  // A rigid rotation has no internal energy.
  const reshape::PileState rigid = reshape::pile_state(pile.boulders);
  EXPECT_LT(rigid.internal_kinetic_J, 1e-12 * rigid.kinetic_J);
  // Random extra motion: König's theorem, and ω = I⁻¹L makes the rigid rotation's energy ½ L·ω the
  // least at that L, so the rest is KE − ½ M V² − ½ L·ω (a second, cancelling, formula).
  std::srand(7);
  const auto noise = [] { return 1e-3 * (std::rand() / double(RAND_MAX) - 0.5); };
  for (std::size_t i = 0; i < pile.boulders.size(); ++i) {
    pile.boulders.velocity_m_s[i] += Vec3(noise(), noise(), noise()) + Vec3(2e-3, 0, 0);
    pile.boulders.spin_rad_s[i] += Vec3(noise(), noise(), noise()) * 1e-2;
  }
  const reshape::PileState s = reshape::pile_state(pile.boulders);
  Vec3 momentum = Vec3::Zero();
  for (std::size_t i = 0; i < pile.boulders.size(); ++i)
    momentum += pile.boulders.mass_kg[i] * pile.boulders.velocity_m_s[i];
  const double rest_J =
      s.kinetic_J - 0.5 * momentum.squaredNorm() / s.mass_kg - 0.5 * s.angular_momentum_kg_m2_s.dot(s.omega_rad_s);
  EXPECT_GT(s.internal_kinetic_J, 0.0);
  EXPECT_NEAR(s.internal_kinetic_J, rest_J, 1e-9 * s.kinetic_J);
}

TEST(Pile, SettlingToRestDampsOnlyTheMotionRelativeToTheRotation) {
  SmallPile pile = small_pile();
  const reshape::ContactChoice contacts =
      reshape::choose_contacts(dem::material_by_name("glass_beads"), pile.boulders, pile.equivalent_radius_m,
                               pile.semi_major_m, spin_rate(), 0.005, 30, G);
  reshape::spin_up(pile.boulders, Vec3(0, 0, spin_rate()));
  dem::SimulationConfig config;
  config.dt_s = contacts.dt_s;
  config.skin_m = 0.5;
  // the stage's contacts: without turning springs the same damping leaves a ratio that grows
  // (7e-10 to 1.7e-9 over 20 000 s, docs/reshape.md), the springs turning against the pile
  config.tangential_spring_turns = true;
  const std::vector<double> radii = pile.boulders.radius_m;
  dem::Simulation sim(std::move(pile.boulders), {contacts.material}, config);
  sim.add_force_term(std::make_unique<dem::SelfGravity>(radii, dem::SelfGravityOptions{G}));
  // glass beads (restitution 0.95) ring for hours undamped; τ = 200 s
  const reshape::QuietResult r = reshape::settle_quietly(sim, {200, 10, 1e-10, 2000, 30000, 500});
  ASSERT_TRUE(r.settled) << "ratio " << r.energy_ratio << " after " << r.damped_s << " s damped";
  EXPECT_LT(r.energy_ratio, 1e-10);
  EXPECT_GE(r.held_s, 2000.0);
  EXPECT_GT(r.damped_s, 0.0);
  // The damping moves no angular momentum (the relative motion carries none): isolation's bound.
  EXPECT_LT(r.angular_momentum_drift_relative, 1e-10);
  // The pile still turns at its own rate: ω = I₃(0)/I₃ ω₀ for a compaction about the spin axis.
  const reshape::PileState end = reshape::pile_state(sim.particles());
  const double i3_ratio = r.samples.front().principal_moments_kg_m2.z() / end.principal_moments_kg_m2.z();
  EXPECT_NEAR(end.omega_rad_s.norm() / spin_rate(), i3_ratio, 1e-6);
  // A damping books what it takes as dissipated: the ledger does not move across one call, which
  // here takes three quarters of the kinetic energy (the references at rest: ½ m (1 − ¼) v²).
  const double kinetic_J = sim.energies().kinetic(), before_J = sim.energies().balance();
  const std::vector<Vec3> at_rest(sim.particles().size(), Vec3::Zero());
  sim.damp_motion_about(0.5, at_rest, at_rest);
  EXPECT_NEAR(sim.energies().kinetic(), 0.25 * kinetic_J, 1e-12 * kinetic_J);
  EXPECT_NEAR(sim.energies().balance(), before_J, 1e-12 * kinetic_J);
}
