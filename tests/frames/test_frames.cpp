#include <gtest/gtest.h>

#include <cmath>

#include "tidepile/core/carlson.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/rng.hpp"
#include "tidepile/frames/forcing.hpp"
#include "tidepile/frames/gravity.hpp"
#include "tidepile/frames/local_frame.hpp"

using namespace tidepile;
using namespace tidepile::frames;

// Test values published with the algorithm (Carlson 1995, Numer. Algorithms 10, §3).
TEST(Carlson, PublishedValues) {
  EXPECT_NEAR(carlson_rd(0.0, 2.0, 1.0), 1.7972103521034, 1e-13);
  EXPECT_NEAR(carlson_rd(2.0, 3.0, 4.0), 0.16510527294261, 1e-14);
  for (double x : {1e-6, 0.3, 7.0, 1e6}) EXPECT_NEAR(carlson_rd(x, x, x) * std::pow(x, 1.5), 1.0, 1e-14);
}

TEST(EllipsoidGravity, SphereIsTheShellTheoremField) {
  const EllipsoidGravity sphere{100.0, 100.0, 100.0, 2000.0};
  const Vec3 p(30.0, -40.0, 50.0);
  const Vec3 expected = -4.0 / 3.0 * pi * gravitational_constant_m3_kg_s2 * 2000.0 * p;
  EXPECT_LT((sphere.at(p) - expected).norm(), 1e-14 * expected.norm());
}

// Maclaurin spheroid (a = b > c) in closed form (Chandrasekhar 1969, ch. 5 eq. 36), and Σ A_i = 2.
TEST(EllipsoidGravity, OblateSpheroidClosedFormAndTraceIdentity) {
  const double a = 200.0, c = 120.0, e = std::sqrt(1 - c * c / (a * a));
  const Vec3 coeff = EllipsoidGravity{a, a, c, 1.0}.coefficients();
  const double a1 = std::sqrt(1 - e * e) / (e * e * e) * std::asin(e) - (1 - e * e) / (e * e);
  EXPECT_NEAR(coeff.x(), a1, 1e-14);
  EXPECT_NEAR(coeff.y(), a1, 1e-14);
  EXPECT_NEAR(coeff.z(), 2.0 / (e * e) - 2.0 * std::sqrt(1 - e * e) / (e * e * e) * std::asin(e), 1e-14);
  const Vec3 triaxial = EllipsoidGravity{219.1, 156.5, 125.2, 2230.0}.coefficients();
  EXPECT_NEAR(triaxial.sum(), 2.0, 1e-14);
  EXPECT_LT(triaxial.x(), triaxial.y());  // weakest pull along the long axis
  EXPECT_LT(triaxial.y(), triaxial.z());
}

// Outside a homogeneous sphere the field is the point mass's (shell theorem), exactly.
TEST(EllipsoidGravity, OutsideASphereIsThePointMass) {
  const double r = 100.0, rho = 2000.0, gm = gravitational_constant_m3_kg_s2 * rho * 4.0 / 3.0 * pi * r * r * r;
  const EllipsoidGravity sphere{r, r, r, rho};
  for (const Vec3& p : {Vec3(150.0, 0, 0), Vec3(-70.0, 80.0, 90.0), Vec3(1e5, -2e5, 3e4)}) {
    const Vec3 expected = -gm * p / std::pow(p.norm(), 3);
    EXPECT_LT((sphere.at(p) - expected).norm(), 1e-13 * expected.norm()) << p.transpose();
  }
}

// Outside the triaxial ellipsoid: continuous through the surface, and far away the point mass plus
// MacCullagh's quadrupole (I of the homogeneous ellipsoid, m/5 (b²+c², …)), to the O((a/r)⁴)
// of the next term.
TEST(EllipsoidGravity, OutsideATriaxialEllipsoidIsContinuousAndTendsToTheQuadrupole) {
  const double a = 219.1, b = 156.5, c = 125.2, rho = 2230.0;
  const EllipsoidGravity e{a, b, c, rho};
  const double mass = rho * 4.0 / 3.0 * pi * a * b * c, G = gravitational_constant_m3_kg_s2;
  for (const Vec3& d : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, -2, 3).normalized()}) {
    const Vec3 surface = d / d.cwiseQuotient(Vec3(a, b, c)).norm();
    const Vec3 in = e.at(surface * (1 - 1e-9)), out = e.at(surface * (1 + 1e-9));
    EXPECT_LT((in - out).norm(), 1e-7 * in.norm()) << d.transpose();
    EXPECT_EQ(e.confocal_parameter_m2(surface * (1 - 1e-9)), 0.0);
  }
  const Mat3 I = Vec3(b * b + c * c, a * a + c * c, a * a + b * b).asDiagonal() * (mass / 5.0);
  for (const double scale : {10.0, 40.0}) {
    const Vec3 p = scale * a * Vec3(0.6, -0.3, 0.74).normalized();
    const double r = p.norm();
    // −∇ of V = −GM/r − G (tr I r² − 3 pᵀ I p) / (2 r⁵)
    const Vec3 mono = -G * mass * p / (r * r * r);
    const Vec3 quad = 0.5 * G *
                      ((2.0 * I.trace() * p - 6.0 * I * p) / std::pow(r, 5) -
                       5.0 * (I.trace() * r * r - 3.0 * p.dot(I * p)) * p / std::pow(r, 7));
    EXPECT_LT((e.at(p) - mono - quad).norm(), 3.0 * std::pow(a / r, 4) * mono.norm()) << scale;
    EXPECT_GT((e.at(p) - mono).norm(), 0.5 * quad.norm()) << scale;  // the quadrupole is really there
  }
}

TEST(SphereSumGravity, PointMassOutsideLinearInsideContinuousAtSurface) {
  MatN3 centre(1, 3);
  centre << 1.0, 2.0, 3.0;
  const VecX radius = VecX::Constant(1, 10.0), mass = VecX::Constant(1, 1e9);
  const double gm = gravitational_constant_m3_kg_s2 * 1e9;
  const Vec3 outside = sphere_sum_gravity(centre, radius, mass, Vec3(31.0, 2.0, 3.0));
  EXPECT_NEAR(outside.x(), -gm / 900.0, 1e-15 * gm);
  const Vec3 inside = sphere_sum_gravity(centre, radius, mass, Vec3(6.0, 2.0, 3.0));
  EXPECT_NEAR(inside.x(), -gm * 5.0 / 1000.0, 1e-15 * gm);
  const Vec3 just_in = sphere_sum_gravity(centre, radius, mass, Vec3(11.0 - 1e-9, 2.0, 3.0));
  const Vec3 just_out = sphere_sum_gravity(centre, radius, mass, Vec3(11.0 + 1e-9, 2.0, 3.0));
  EXPECT_NEAR(just_in.x(), just_out.x(), 1e-9 * gm);
}

TEST(LocalFrame, OrthonormalRightHandedWithZAlongTheNormal) {
  Rng rng(3);
  std::vector<Vec3> normals = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ(), Vec3(1e-12, 0, 1)};
  for (int i = 0; i < 100; ++i) normals.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  for (const Vec3& n : normals) {
    const LocalFrame f = make_local_frame(Vec3::Zero(), n);
    EXPECT_LT((f.loc_to_bdy.transpose() * f.loc_to_bdy - Mat3::Identity()).norm(), 1e-15) << n.transpose();
    EXPECT_NEAR(f.loc_to_bdy.determinant(), 1.0, 1e-15);
    EXPECT_LT((f.loc_to_bdy.col(2) - n.normalized()).norm(), 1e-15);
  }
  const LocalFrame north_pole = make_local_frame(Vec3(0, 0, 125.2), Vec3::UnitZ());
  EXPECT_LT((north_pole.loc_to_bdy - Mat3::Identity()).norm(), 1e-15);
  const LocalFrame px = make_local_frame(Vec3(219.1, 0, 0), Vec3::UnitX());
  EXPECT_LT((px.loc_to_bdy.col(0) - Vec3::UnitY()).norm(), 1e-15);  // east
  EXPECT_LT((px.loc_to_bdy.col(1) - Vec3::UnitZ()).norm(), 1e-15);  // north
}

TEST(Forcing, SlopeAnglesOfKnownVectors) {
  const SlopeAngles level = slope_angles(Vec3(0, 0, -1e-4));
  EXPECT_DOUBLE_EQ(level.magnitude_m_s2, 1e-4);
  EXPECT_EQ(level.slope_rad, 0.0);
  const double tilt = 0.3, azimuth = -2.0;
  const Vec3 tilted =
      2e-4 * Vec3(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth), -std::cos(tilt));
  const SlopeAngles s = slope_angles(tilted);
  EXPECT_NEAR(s.slope_rad, tilt, 1e-15);
  EXPECT_NEAR(s.deflection_rad, azimuth, 1e-15);
  EXPECT_NEAR(s.magnitude_m_s2, 2e-4, 1e-19);
  EXPECT_NEAR(critical_slope_rad(0.43, 0.1), std::atan(0.43) - 0.1, 1e-16);
}

TEST(Forcing, CentrifugalLtifAndCoriolisOfASpinningFrame) {
  const Vec3 omega(0, 0, 2 * pi / (30.4 * 3600));
  const Vec3 equator(156.5, 0, 0);
  EXPECT_NEAR(centrifugal(omega, equator).x(), omega.squaredNorm() * 156.5, 1e-22);
  EXPECT_NEAR(centrifugal(omega, Vec3(0, 0, 125.2)).norm(), 0.0, 1e-30);  // on the axis
  EXPECT_NEAR(ltif(Vec3(0, 0, 1e-9), equator).y(), -1e-9 * 156.5, 1e-24);
  EXPECT_NEAR(coriolis(omega, Vec3(1e-3, 0, 0)).y(), -2 * omega.z() * 1e-3, 1e-24);
}

// For a point mass planet along x at distance D, the tidal field at a point r ≪ D is
// (2x, −y, −z) GM/D³ to first order in r/D (the classical tidal tensor).
TEST(Forcing, TidalAccelerationMatchesTheTidalTensor) {
  const double gm = 3.986004418e14, d = 5.6 * 6371e3;
  const Vec3 planet(d, 0, 0);
  const Vec3 com_acc = planet_attraction(gm, planet, Vec3::Zero());
  for (const Vec3& p : {Vec3(219.1, 0, 0), Vec3(0, 156.5, 0), Vec3(0, 0, 125.2)}) {
    const Vec3 expected = gm / (d * d * d) * Vec3(2 * p.x(), -p.y(), -p.z());
    const Vec3 got = tidal(gm, planet, p, com_acc);
    EXPECT_LT((got - expected).norm(), 3.0 * p.norm() / d * expected.norm()) << p.transpose();  // O(r/D) next term
  }
}

TEST(Forcing, ForcingAtSumsTheFourTerms) {
  const BodyInstant body{Vec3(0, 0, 5e-5), Vec3(1e-10, 0, 0), Vec3(4e7, 1e6, 0), Vec3(0.2, 0.01, 0)};
  const Vec3 site(0, 156.5, 0), fa(0, -1e-4, 0);
  const ForcingTerms t = forcing_at(3.986e14, body, site, fa);
  const Vec3 expected = fa + planet_attraction(3.986e14, body.planet, site) - body.com_acceleration -
                        body.omega.cross(body.omega.cross(site)) - body.omega_dot.cross(site);
  EXPECT_LT((t.total() - expected).norm(), 1e-18);
}
