// The local stage's non-inertial forcing (paper Eq. 5) as a DEM force term.
#include <gtest/gtest.h>

#include <cmath>

#include "tidepile/core/constants.hpp"
#include "tidepile/dem/material.hpp"
#include "tidepile/dem/simulation.hpp"
#include "tidepile/frames/forcing.hpp"
#include "tidepile/frames/local_frame_force.hpp"

using namespace tidepile;
using namespace tidepile::frames;

namespace {

/// A record with constant ω about z, no planet (gm = 0), no self-gravity.
SiteRecord spinning_frame(double omega_rad_s, const Vec3& site) {
  SiteRecord r;
  r.time_s = VecX::LinSpaced(3, 0.0, 1e4);
  r.effective_gravity = MatN3::Zero(3, 3);
  r.omega = MatN3::Zero(3, 3);
  r.omega.col(2).setConstant(omega_rad_s);
  r.omega_dot = MatN3::Zero(3, 3);
  r.planet_position = MatN3::Constant(3, 3, 1e9);
  r.com_acceleration = MatN3::Zero(3, 3);
  r.self_gravity = Vec3::Zero();
  r.self_gravity_gradient = Mat3::Zero();
  r.site_position = site;
  return r;
}

/// A grain at rest in inertial space seen from the rotating frame, integrated by the DEM engine
/// under centrifugal + Coriolis only; returns its position error against the exact rotation.
double free_grain_error(double dt_s) {
  const double omega = 0.01, t_end = 100.0;
  const Vec3 site(1.0, 0.0, 0.0), r0(0.3, 0.2, 0.1);
  const SiteRecord rec = spinning_frame(omega, site);
  dem::Particles p;
  p.add(0, r0, 0.01, 1e-2, 0, false);
  p.velocity_m_s[0] = -Vec3(0, 0, omega).cross(site + r0);  // at rest in inertial space
  dem::SimulationConfig config;
  config.dt_s = dt_s;
  config.skin_m = 0.01;
  config.box = dem::Box{false, false, Vec3::Constant(-10), Vec3::Constant(10)};
  dem::Simulation sim(std::move(p), {dem::material_by_name("smooth")}, config);
  LocalTerms terms;
  terms.self_gravity = terms.tidal = terms.ltif = false;
  sim.add_force_term(make_local_frame_force(rec, terms, {}));
  sim.step(static_cast<std::int64_t>(std::llround(t_end / dt_s)));
  const Vec3 inertial = site + r0;
  const double angle = -omega * t_end;  // the frame turned by ω t: the grain turns back by it
  const Vec3 expected(std::cos(angle) * inertial.x() - std::sin(angle) * inertial.y(),
                      std::sin(angle) * inertial.x() + std::cos(angle) * inertial.y(), inertial.z());
  return (sim.particles().position_m[0] + site - expected).norm();
}

SiteRecord flyby_like_record() {
  SiteRecord r = spinning_frame(2 * pi / (30.4 * 3600), Vec3(0, 156.5, 0));
  r.gm_m3_s2 = 3.986004418e14;
  r.omega_dot.col(0).setConstant(1e-11);
  for (int k = 0; k < 3; ++k) {
    const Vec3 planet(3.6e7, 2e6 * (k - 1), 1e6);
    r.planet_position.row(k) = planet;
    r.com_acceleration.row(k) = planet_attraction(r.gm_m3_s2, planet, Vec3::Zero());
  }
  r.self_gravity = Vec3(0, 0, -1e-4);
  r.self_gravity_gradient = Mat3(Vec3(-2e-7, -3e-7, -5e-7).asDiagonal());
  return r;
}

}  // namespace

// Second method: the exact inertial straight line (here: rest) seen from the rotating frame.
TEST(LocalFrameForce, FreeGrainFollowsTheInertialMotionWithSecondOrderError) {
  const double coarse = free_grain_error(0.04), fine = free_grain_error(0.02);
  EXPECT_LT(fine, 1e-4);
  EXPECT_NEAR(coarse / fine, 4.0, 0.6);  // leapfrog: second order
}

TEST(LocalFrameForce, FullFormAtTheOriginAtRestIsTheUniformForm) {
  const SiteRecord rec = flyby_like_record();
  const SiteInterpolant interp(rec);
  const FrameInstant f = interp.at(3000.0);
  LocalTerms full, uniform;
  uniform.full_form = false;
  const Vec3 a_full = local_acceleration(rec, f, full, Vec3::Zero(), Vec3::Zero());
  const Vec3 a_uniform = local_acceleration(rec, f, uniform, Vec3(0.3, -0.2, 0.4), Vec3(1e-3, 0, 0));
  EXPECT_LT((a_full - a_uniform).norm(), 1e-22);
  const ForcingTerms terms = forcing_at(rec.gm_m3_s2, BodyInstant{f.omega, f.omega_dot, f.planet, f.com_acceleration},
                                        rec.site_position, rec.self_gravity);
  EXPECT_LT((a_uniform - terms.total()).norm(), 1e-22);
}

// Over a pile-sized offset r the full form differs from the uniform one by the gradients:
// the tidal tensor, the centrifugal and LTIF terms at r, F_A's gradient, and Coriolis.
TEST(LocalFrameForce, FullMinusUniformIsTheGradientTerms) {
  const SiteRecord rec = flyby_like_record();
  const FrameInstant f = SiteInterpolant(rec).at(5000.0);
  LocalTerms full, uniform;
  uniform.full_form = false;
  const Vec3 r(0.4, -0.3, 0.25), v(2e-4, 1e-4, -3e-4);
  const Vec3 difference = local_acceleration(rec, f, full, r, v) - local_acceleration(rec, f, uniform, r, v);
  const double d = f.planet.norm();
  const Vec3 u = f.planet / d;
  const Vec3 tidal_tensor_r = rec.gm_m3_s2 / (d * d * d) * (3 * u * u.dot(r) - r);
  const Vec3 expected = rec.self_gravity_gradient * r + tidal_tensor_r + centrifugal(f.omega, r) +
                        ltif(f.omega_dot, r) + coriolis(f.omega, v);
  EXPECT_LT((difference - expected).norm(), 1e-6 * expected.norm());
}

TEST(LocalFrameForce, ClockHoldsThenRunsOrStaysFrozen) {
  const ForcingClock hold{-14400.0, 600.0, false}, frozen{-14400.0, 600.0, true};
  EXPECT_EQ(hold.forcing_time(100.0), -14400.0);
  EXPECT_EQ(hold.forcing_time(700.0), -14300.0);
  EXPECT_EQ(frozen.forcing_time(1e5), -14400.0);
}

TEST(LocalFrameForce, SwitchedOffTermsContributeNothing) {
  const SiteRecord rec = flyby_like_record();
  const FrameInstant f = SiteInterpolant(rec).at(0.0);
  LocalTerms none{true, false, false, false, false, false};
  EXPECT_EQ(local_acceleration(rec, f, none, Vec3(1, 2, 3), Vec3(1, 1, 1)), Vec3::Zero());
  LocalTerms only_coriolis{true, false, false, false, false, true};
  EXPECT_EQ(local_acceleration(rec, f, only_coriolis, Vec3(1, 2, 3), Vec3(1, 0, 0)), coriolis(f.omega, Vec3(1, 0, 0)));
  EXPECT_EQ(make_local_frame_force(rec, only_coriolis, {})->name(), "local_frame(full:coriolis)");
  EXPECT_EQ(make_local_frame_force(rec, LocalTerms{false, true, true, false, false, true}, {})->name(),
            "local_frame(uniform:self_gravity,tidal)");
}
