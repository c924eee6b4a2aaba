// The flyby's orbit against the analytic Kepler orbit, and the conserved quantities.
#include <gtest/gtest.h>

#include "body_fixtures.hpp"
#include "tidepile/body/kepler.hpp"

namespace {
using namespace tidepile;
using namespace tidepile::body;
using namespace tidepile::body::testing;

TEST(Orbit, DefaultFlybyFollowsTheAnalyticHyperbola) {
  const Model m = lattice_model(500);
  const RigidBody body = rigid_body(m);
  const FlybyConfig c = default_flyby(1);
  const FlybyRecord rec = run_flyby(body, marker_positions(m), c);
  // Record vs Kepler's equation at every sample (the model's own O((size/R)²) departure from a
  // point mass is ~1e-11, below the bound).
  EXPECT_LT(rec.errors.orbit_position_error_relative, 1e-9);
  EXPECT_LT(rec.errors.energy_drift_relative, 1e-10);
  EXPECT_LT(rec.errors.angular_momentum_drift_relative, 1e-10);
  // Perigee found in the record: at t = 0 and r_p.
  EXPECT_NEAR(rec.perigee_time_s, 0.0, 1e-6);
  EXPECT_NEAR(rec.perigee_distance_m / c.perigee_distance_m, 1.0, 1e-12);
  EXPECT_NEAR(rec.perigee_speed_m_s / c.perigee_speed_m_s, 1.0, 1e-12);
  // 18 R_E to perigee takes ≈ 4.04 h (SPEC §3), and the record starts and ends at 18 R_E.
  EXPECT_NEAR(-rec.start_time_s / 3600.0, 4.04, 0.005);
  EXPECT_NEAR(rec.end_time_s, -rec.start_time_s, 1e-9);
  EXPECT_NEAR(rec.position_m.row(0).norm() / c.start_distance_m, 1.0, 1e-9);
  EXPECT_NEAR(rec.position_m.row(rec.position_m.rows() - 1).norm() / c.end_distance_m, 1.0, 1e-9);
  const KeplerOrbit orbit(scene::planet_gm_m3_s2, c.perigee_distance_m, c.perigee_speed_m_s);
  EXPECT_NEAR(orbit.eccentricity(), 5.32, 0.005);     // SPEC §3: e ≈ 5.32
  EXPECT_NEAR(orbit.v_infinity_m_s(), 6940.0, 10.0);  // v∞ ≈ 6.94 km/s
}

TEST(Orbit, EllipticFlybyFollowsKeplersEquation) {
  const Model m = lattice_model(200);
  const RigidBody body = rigid_body(m);
  FlybyConfig c = default_flyby(5);
  c.perigee_speed_m_s = 4000.0;  // bound: e ≈ 0.43, apogee ≈ 14 R_E
  c.start_distance_m = c.end_distance_m = 12.0 * scene::planet_radius_m;
  const FlybyRecord rec = run_flyby(body, marker_positions(m), c);
  const KeplerOrbit orbit(scene::planet_gm_m3_s2, c.perigee_distance_m, c.perigee_speed_m_s);
  ASSERT_LT(orbit.eccentricity(), 1.0);
  EXPECT_LT(rec.errors.orbit_position_error_relative, 1e-9);
  EXPECT_LT(rec.errors.energy_drift_relative, 1e-10);
  EXPECT_LT(rec.errors.angular_momentum_drift_relative, 1e-10);
  EXPECT_NEAR(rec.position_m.row(0).norm() / c.start_distance_m, 1.0, 1e-9);
}

}  // namespace

namespace {
using namespace tidepile;
using namespace tidepile::body;

TEST(Orbit, FiducialTrajectoriesFollowTheNumbering) {
  // Sets: planet along +x (1–4), +y (5–8), +z (9–12); planes {1,2,5,6} xy, {3,4,9,10} xz,
  // {7,8,11,12} yz (paper §3.2); odd numbers in the xy plane are prograde with the spin (+z).
  const int plane_normal_axis[12] = {2, 2, 1, 1, 2, 2, 0, 0, 1, 1, 0, 0};
  for (int n = 1; n <= 12; ++n) {
    const Quat q = perigee_attitude(fiducial_geometry(n));
    // SPC at perigee: the body at +x r_p moving along +y; the planet at the origin.
    const Vec3 r(1, 0, 0), v(0, 1, 0);
    const Vec3 planet_body = q.conjugate() * Vec3(-r);
    const Vec3 normal_body = q.conjugate() * Vec3(r.cross(v));
    EXPECT_LT((planet_body - Vec3::Unit((n - 1) / 4)).norm(), 1e-15) << n;
    const double sense = n % 2 == 1 ? 1.0 : -1.0;
    EXPECT_LT((normal_body - sense * Vec3::Unit(plane_normal_axis[n - 1])).norm(), 1e-15) << n;
  }
}

}  // namespace
