// The forcing stage's physics (issue 6): sites, F_E and its parts, slope angles, both gravity models.
#include <gtest/gtest.h>

#include <cmath>

#include "tidepile/body/ellipsoid.hpp"
#include "tidepile/body/flyby.hpp"
#include "tidepile/body/mass_properties.hpp"
#include "tidepile/body/packing.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/frames/interpolation.hpp"
#include "tidepile/frames/site_forcing.hpp"
#include "tidepile/frames/surface_map.hpp"

using namespace tidepile;
using namespace tidepile::frames;

namespace {

constexpr double gm_earth = 3.986004418e14;
const Vec3 apophis_axes(219.1, 156.5, 125.2);

BodyShape aligned_shape(const Vec3& axes) { return {axes, Vec3::Zero(), Mat3::Identity()}; }

SelfGravityModels ellipsoid_only(const Vec3& axes, double density) {
  SelfGravityModels m;
  m.centres_m = MatN3::Zero(0, 3);
  m.radii_m = VecX::Zero(0);
  m.masses_kg = VecX::Zero(0);
  m.ellipsoid = {axes.x(), axes.y(), axes.z(), density};
  m.shape = aligned_shape(axes);
  return m;
}

/// A body spinning about z with the planet on a straight line past it (or absent: gm = 0),
/// `planet_z` above the body's equatorial plane.
BodyMotion straight_pass(double gm, int samples, double spin_rad_s, double planet_z = 0.0) {
  BodyMotion m;
  m.gm_m3_s2 = gm;
  m.time_s = VecX::LinSpaced(samples, -3600.0, 3600.0);
  m.omega = MatN3::Zero(samples, 3);
  m.omega.col(2).setConstant(spin_rad_s);
  m.omega_dot = MatN3::Zero(samples, 3);
  m.planet.resize(samples, 3);
  m.com_acceleration.resize(samples, 3);
  for (int k = 0; k < samples; ++k) {
    const double t = m.time_s(k), phase = -spin_rad_s * t;  // the planet seen from the rotating body
    const Vec3 inertial(3.6e7, 8.4e3 * t, 0.0);
    m.planet.row(k) = Vec3(std::cos(phase) * inertial.x() - std::sin(phase) * inertial.y(),
                           std::sin(phase) * inertial.x() + std::cos(phase) * inertial.y(), planet_z);
    const Vec3 p = m.planet.row(k).transpose();
    m.com_acceleration.row(k) = gm * p / (p.squaredNorm() * p.norm());
  }
  return m;
}

}  // namespace

TEST(Sites, PolesLatLonAndDirectionsLandOnTheSurface) {
  const BodyShape shape = aligned_shape(apophis_axes);
  const auto sites = parse_sites("p_x, -p_y, p_z, lat:0:lon:90, dir:0:0:-2", shape);
  ASSERT_EQ(sites.size(), 5u);
  EXPECT_LT((sites[0].frame.origin_bdy - Vec3(219.1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((sites[1].frame.origin_bdy - Vec3(0, -156.5, 0)).norm(), 1e-12);
  EXPECT_EQ(sites[1].key, "mp_y");
  EXPECT_LT((sites[3].frame.origin_bdy - Vec3(0, 156.5, 0)).norm(), 1e-9);
  EXPECT_LT((sites[4].frame.loc_to_bdy.col(2) - Vec3(0, 0, -1)).norm(), 1e-15);
  for (const char* bad : {"p_w", "lat:91:lon:0", "dir:0:0:0", "lat:x:lon:1", "p_x,p_x"})
    EXPECT_THROW(parse_sites(bad, shape), InputError) << bad;
}

// Without a planet, F_E = F_A + centrifugal and, on a homogeneous ellipsoid spinning about z,
// both point along the normal at the three poles: θ = 0 there.
TEST(SiteForcing, NoPlanetLevelPoles) {
  const SelfGravityModels models = ellipsoid_only(apophis_axes, 2230.0);
  const BodyMotion motion = straight_pass(0.0, 11, 2 * pi / (30.4 * 3600));
  for (const char* pole : {"p_x", "p_y", "p_z"}) {
    const Site site = parse_sites(pole, models.shape).front();
    const SiteForcing f = site_forcing(motion, site, models.ellipsoid_at(site), models, 0.9);
    for (Eigen::Index k = 0; k < motion.samples(); ++k) {
      EXPECT_LT(f.slope(k), 1e-15) << pole;
      const Vec3 expected =
          f.self_gravity + site.frame.to_loc(centrifugal(motion.omega.row(k).transpose(), site.frame.origin_bdy));
      EXPECT_LT((f.effective.row(k).transpose() - expected).norm(), 1e-20);
      EXPECT_EQ(f.tidal.row(k).norm(), 0.0);
    }
  }
}

// A homogeneous sphere pulls with GM/r² at its surface, whichever way the site is found.
TEST(SiteForcing, SphereSurfaceGravityIsGmOverRSquared) {
  const double r = 162.5, rho = 2400.0, mass = rho * 4.0 / 3.0 * pi * r * r * r;
  const SelfGravityModels models = ellipsoid_only(Vec3::Constant(r), rho);
  for (const char* s : {"p_x", "lat:33:lon:-120", "dir:1:-2:3"}) {
    const Site site = parse_sites(s, models.shape).front();
    const Vec3 g = site.frame.to_loc(models.ellipsoid_at(site));
    EXPECT_NEAR(g.z(), -gravitational_constant_m3_kg_s2 * mass / (r * r), 1e-15) << s;
    EXPECT_NEAR(std::hypot(g.x(), g.y()), 0.0, 1e-18) << s;
  }
}

// The sum over the spheres of a 2855-sphere hcp model and the homogeneous ellipsoid of the same
// mass: at the poles they differ by the model's granularity and its centres-inside bulk. Measured
// here (lattice of the default scene): below 9%, largest at the short-axis pole; the bound asserted
// is the measured one rounded up, so a change of either model shows.
TEST(SiteForcing, SphereSumAndEllipsoidAgreeWithinTheMeasuredBound) {
  const body::Ellipsoid shape{apophis_axes};
  const auto fill = body::lattice_fill_to_count(shape, body::Lattice::hcp, 2855);
  const double mass = 4e10;
  SelfGravityModels models = ellipsoid_only(apophis_axes, mass / shape.volume_m3());
  models.centres_m = fill.spheres.centre_m;
  models.radii_m = fill.spheres.radius_m;
  models.masses_kg = VecX::Constant(fill.spheres.size(), mass / static_cast<double>(fill.spheres.size()));
  const Vec3 com = models.centres_m.colwise().mean();
  models.centres_m.rowwise() -= com.transpose();
  for (const char* pole : {"p_x", "p_y", "p_z", "-p_x", "-p_y", "-p_z"}) {
    const Site site = parse_sites(pole, models.shape).front();
    const Vec3 spheres = models.spheres_at(site), ellipsoid = models.ellipsoid_at(site);
    EXPECT_LT((spheres - ellipsoid).norm() / ellipsoid.norm(), 0.09) << pole;
  }
}

TEST(SiteForcing, PartsSumToTheTotalAndTheTidalPeakIsAlongThePlanet) {
  const SelfGravityModels models = ellipsoid_only(apophis_axes, 2230.0);
  const BodyMotion motion = straight_pass(gm_earth, 401, 0.0);
  const Site site = parse_sites("p_x", models.shape).front();
  const SiteForcing f = site_forcing(motion, site, models.ellipsoid_at(site), models, 0.9);
  const MatN3 parts = (f.tidal + f.centrifugal + f.ltif).rowwise() + f.self_gravity.transpose();
  EXPECT_LT((parts - f.effective).cwiseAbs().maxCoeff(), 1e-20);
  // At closest approach the planet is along +x (the site's normal): tidal ≈ 2GM a/d³ outward.
  const Eigen::Index mid = 200;
  const double d = 3.6e7, expected = 2 * gm_earth * 219.1 / (d * d * d);
  EXPECT_NEAR(f.tidal(mid, 2), expected, 3 * 219.1 / d * expected);
  EXPECT_EQ(argmax_abs(f.tidal_magnitude), mid);
}

TEST(SiteForcing, DeflectionHasNoWrapAroundJumps) {
  // A fast-spinning body sweeps a planet above its equator around the pole p_z, where F_A and the
  // centrifugal term are normal: α follows the planet's azimuth through four revolutions.
  const SelfGravityModels models = ellipsoid_only(apophis_axes, 2230.0);
  const BodyMotion motion = straight_pass(gm_earth, 2001, 2 * pi / 1800.0, 1.0e7);
  const Site site = parse_sites("p_z", models.shape).front();
  const SiteForcing f = site_forcing(motion, site, models.ellipsoid_at(site), models, 0.9);
  for (Eigen::Index k = 1; k < f.deflection.size(); ++k)
    ASSERT_LT(std::abs(f.deflection(k) - f.deflection(k - 1)), pi) << k;
  EXPECT_GT(std::abs(f.deflection(f.deflection.size() - 1) - f.deflection(0)), 4 * pi);  // it did turn
}

TEST(SiteForcing, StrongDurationOfAKnownPeak) {
  // y = exp(−t²/τ²) stays above 0.9 for |t| < τ sqrt(ln(1/0.9)).
  const VecX t = VecX::LinSpaced(20001, -5000.0, 5000.0);
  const double tau = 1200.0;
  const VecX y = (-(t.array() / tau).square()).exp().matrix();
  EXPECT_NEAR(strong_duration_s(t, y, 0.9), 2 * tau * std::sqrt(std::log(1 / 0.9)), 0.01);
}

TEST(Interpolation, HermiteIsExactForCubicsAndFourthOrderOtherwise) {
  const VecX t = VecX::LinSpaced(9, 0.0, 8.0);
  MatN3 v(9, 3), dv(9, 3);
  for (int k = 0; k < 9; ++k) {
    const double x = t(k);
    v.row(k) << x * x * x - 2 * x, 1.0, -x * x;
    dv.row(k) << 3 * x * x - 2, 0.0, -2 * x;
  }
  const CubicSeries exact(t, v, dv);
  EXPECT_NEAR(exact.at(3.3).x(), 3.3 * 3.3 * 3.3 - 6.6, 1e-12);
  EXPECT_NEAR(exact.at(7.9).z(), -7.9 * 7.9, 1e-12);
  // Finite-difference slopes (second order) make the interpolation third order: the error
  // estimate falls by ~2³ when the step halves.
  const auto estimate = [](int n) {
    const VecX tt = VecX::LinSpaced(n, 0.0, 6.0);
    MatN3 s = MatN3::Zero(n, 3);
    s.col(0) = tt.array().sin().matrix();
    return interpolation_error_estimate(tt, s);
  };
  const double ratio = estimate(61) / estimate(121);
  EXPECT_GT(ratio, 7.0);
  EXPECT_LT(ratio, 9.5);
}

TEST(SurfaceMap, CellCentresCoverTheSphereAndMatchTheSiteSeries) {
  const SelfGravityModels models = ellipsoid_only(apophis_axes, 2230.0);
  const BodyMotion motion = straight_pass(gm_earth, 61, 2 * pi / (30.4 * 3600));
  const SurfaceMap map = surface_map(motion, models, SelfGravityModel::ellipsoid, 8, 4);
  EXPECT_NEAR(map.longitude_rad(0), -pi + pi / 8, 1e-15);
  EXPECT_NEAR(map.latitude_rad(3), pi / 2 - pi / 8, 1e-15);
  const Site site =
      site_along("cell",
                 Vec3(std::cos(map.latitude_rad(1)) * std::cos(map.longitude_rad(5)),
                      std::cos(map.latitude_rad(1)) * std::sin(map.longitude_rad(5)), std::sin(map.latitude_rad(1))),
                 models.shape);
  const SiteForcing f = site_forcing(motion, site, models.ellipsoid_at(site), models, 0.9);
  EXPECT_NEAR(map.max_abs_delta_slope_rad(1, 5), std::abs(f.delta_slope(f.max_index)), 1e-15);
  EXPECT_NEAR(map.delta_slope_perigee_rad(1, 5), f.delta_slope(30), 1e-15);  // t = 0 is sample 30
}

namespace {

/// The default body model (SPEC §3): the symmetric fcc lattice of about 2855 spheres in the
/// 1.4 : 1.0 : 0.8 ellipsoid of equivalent radius 162.5 m, 4e10 kg, in its principal-axis frame.
struct DefaultBody {
  body::RigidModel model;
  SelfGravityModels gravity;
};

DefaultBody default_body(body::Placement placement = body::Placement::symmetric,
                         body::Lattice lattice = body::Lattice::fcc) {
  const body::Ellipsoid shape = body::Ellipsoid::from_ratios(Vec3(1.4, 1.0, 0.8), 162.5);
  const double mass = 4e10;
  DefaultBody b{body::rigid_model(body::lattice_fill_to_count(shape, lattice, 2855, placement).spheres, shape, mass),
                ellipsoid_only(shape.semi_axes_m, mass / shape.volume_m3())};
  b.gravity.centres_m = b.model.spheres.centre_m;
  b.gravity.radii_m = b.model.spheres.radius_m;
  b.gravity.masses_kg = b.model.masses_kg;
  b.gravity.shape = {shape.semi_axes_m, b.model.construction.centre_of_mass_m, b.model.construction.principal_axes};
  return b;
}

}  // namespace

// The paper picks its test sites "since the effective gravity slope angle is near zero at these
// locations" (§3.2). The symmetric lattice's own field is along the normal at the six poles by
// mirror symmetry (to round-off); the old searched hcp lattice tilts them by degrees.
TEST(LevelPoles, TheSymmetricLatticesOwnFieldIsLevelAtTheSixPolesTheSearchedOneIsNot) {
  const DefaultBody symmetric = default_body();
  const auto own = [](const DefaultBody& b) {
    return pole_slopes_rad(b.gravity.shape, [&](const Site& s) { return b.gravity.spheres_at(s); });
  };
  EXPECT_LT(own(symmetric).maxCoeff(), 1e-13);
  EXPECT_NEAR(static_cast<double>(symmetric.model.spheres.size()), 2855.0, 0.001 * 2855);
  const DefaultBody searched = default_body(body::Placement::searched, body::Lattice::hcp);
  EXPECT_GT(own(searched)(0) * deg_per_rad, 4.0);  // p_x: 4.41 deg (the measurement)
}

// At the start of each of the 12 fiducial records (18 R_E), the tilt left at a pole is the
// encounter's alone: the tangential parts of the tide, the LTIF and the centrifugal term of an ω
// the backward run has tipped off the z axis, with nothing from F_A. Measured: at most 0.082°
// (p_z, set C), below the 0.2° that SPEC §3 asks of a level site.
TEST(LevelPoles, TheDefaultBodyStartsLevelAtTheSixPolesInAllTwelveFiducialOrientations) {
  const DefaultBody b = default_body();
  const body::RigidBody rigid(b.model.spheres.centre_m, b.model.masses_kg, b.model.inertial.inertia_kg_m2, gm_earth,
                              body::TorqueModel::spheres);
  for (int n = 1; n <= 12; ++n) {
    body::FlybyConfig c;
    c.perigee_distance_m = 5.6 * 6371e3;
    c.perigee_speed_m_s = 8400.0;
    c.start_distance_m = c.end_distance_m = 18.0 * 6371e3;
    c.perigee_attitude = body::perigee_attitude(body::fiducial_geometry(n));
    c.spin_omega_body_rad_s = Vec3(0, 0, 2 * pi / (30.4 * 3600));
    c.cadence_s = 600.0;
    const body::FlybyRecord rec = body::run_flyby(rigid, b.model.marker_position_m, c);
    const BodyMotion motion =
        body_motion(gm_earth, rec.perigee_time_s, rec.time_s, rec.quaternion, rec.position_m, rec.acceleration_m_s2,
                    rec.planet_position_m, rec.omega_rad_s, rec.omega_dot_rad_s2);
    for (std::size_t k = 0; k < six_poles.size(); ++k) {
      const Site s = parse_sites(six_poles[k], b.gravity.shape).front();
      const ForcingTerms t = forcing_at(gm_earth, motion.at(0), s.frame.origin_bdy, b.gravity.spheres_at(s));
      const Vec3 f = s.frame.to_loc(t.total());
      const auto tangential = [&](const Vec3& bdy) { return s.frame.to_loc(bdy).head<2>().norm(); };
      const double encounter = tangential(t.tidal) + tangential(t.ltif) + tangential(t.centrifugal);
      const double theta = slope_angles(f).slope_rad;
      // + 1e-12: F_A's tangential round-off (asserted below), seen where the encounter's is nil (p_z, set A)
      EXPECT_LE(std::tan(theta), (1 + 1e-9) * encounter / std::abs(f.z()) + 1e-12)
          << "trajectory " << n << " " << six_poles[k];
      EXPECT_LT(tangential(t.self_gravity), 1e-13 * t.self_gravity.norm()) << six_poles[k];
      EXPECT_LT(theta * deg_per_rad, 0.2) << "trajectory " << n << " " << six_poles[k];
    }
  }
}
