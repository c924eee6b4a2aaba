#include "tidepile/frames/site_forcing.hpp"

#include <cmath>

#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/frames/interpolation.hpp"

namespace tidepile::frames {

namespace {

MatN3 rows_to_loc(const LocalFrame& frame, const MatN3& bdy) {
  return (bdy * frame.loc_to_bdy).eval();  // row-wise R^T v
}

}  // namespace

BodyInstant BodyMotion::at(Eigen::Index k) const {
  return {omega.row(k).transpose(), omega_dot.row(k).transpose(), planet.row(k).transpose(),
          com_acceleration.row(k).transpose()};
}

BodyMotion body_motion(double gm, double perigee_time_s, const VecX& time_s, const Eigen::MatrixXd& q,
                       const MatN3& centre_position, const MatN3& centre_acceleration, const MatN3& planet_position,
                       const MatN3& omega_bdy, const MatN3& omega_dot_bdy) {
  BodyMotion m;
  m.gm_m3_s2 = gm;
  m.perigee_time_s = perigee_time_s;
  m.time_s = time_s;
  m.omega = omega_bdy;
  m.omega_dot = omega_dot_bdy;
  const Eigen::Index n = time_s.size();
  m.planet.resize(n, 3);
  m.com_acceleration.resize(n, 3);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Mat3 spc_from_bdy = Quat(q(k, 0), q(k, 1), q(k, 2), q(k, 3)).normalized().toRotationMatrix();
    m.planet.row(k) = (spc_from_bdy.transpose() * (planet_position.row(k) - centre_position.row(k)).transpose());
    m.com_acceleration.row(k) = (spc_from_bdy.transpose() * centre_acceleration.row(k).transpose());
  }
  return m;
}

SelfGravityModel self_gravity_model_from_name(const std::string& name) {
  if (name == "body") return SelfGravityModel::body;
  if (name == "spheres") return SelfGravityModel::spheres;
  if (name == "ellipsoid") return SelfGravityModel::ellipsoid;
  throw InputError(InputProblem{"parameters", "self_gravity", name, "body, spheres or ellipsoid"});
}

SelfGravityModel SelfGravityModels::resolved(SelfGravityModel model) const {
  if (model != SelfGravityModel::body) return model;
  return has_spheres() ? SelfGravityModel::spheres : SelfGravityModel::ellipsoid;
}

Vec3 SelfGravityModels::at(const Site& site, SelfGravityModel model) const {
  return resolved(model) == SelfGravityModel::spheres ? spheres_at(site) : ellipsoid_at(site);
}

Vec3 SelfGravityModels::spheres_at(const Site& site) const {
  return sphere_sum_gravity(centres_m, radii_m, masses_kg, site.frame.origin_bdy);
}

Vec3 SelfGravityModels::ellipsoid_at(const Site& site) const {
  // The ellipsoid's field is about its own centre, in the construction frame.
  return shape.construction_axes.transpose() * ellipsoid.at(site.construction_point_m);
}

Mat3 SelfGravityModels::ellipsoid_gradient_bdy() const {
  const Mat3 construction =
      (-2.0 * pi * gravitational_constant_m3_kg_s2 * ellipsoid.density_kg_m3 * ellipsoid.coefficients()).asDiagonal();
  return shape.construction_axes.transpose() * construction * shape.construction_axes;
}

VecX delta_slope_history(const BodyMotion& motion, const Site& site, const Vec3& fa, double* start_slope_rad) {
  const Eigen::Index n = motion.samples();
  VecX dtheta(n);
  double theta0 = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const Vec3 f = site.frame.to_loc(forcing_at(motion.gm_m3_s2, motion.at(k), site.frame.origin_bdy, fa).total());
    const double theta = slope_angles(f).slope_rad;
    if (k == 0) theta0 = theta;
    dtheta(k) = theta - theta0;
  }
  if (start_slope_rad != nullptr) *start_slope_rad = theta0;
  return dtheta;
}

SiteForcing site_forcing(const BodyMotion& motion, const Site& site, const Vec3& fa, const SelfGravityModels& models,
                         double strong_fraction) {
  const Eigen::Index n = motion.samples();
  const LocalFrame& frame = site.frame;
  SiteForcing s;
  s.self_gravity = frame.to_loc(fa);
  s.self_gravity_spheres = frame.to_loc(models.spheres_at(site));
  s.self_gravity_ellipsoid = frame.to_loc(models.ellipsoid_at(site));
  s.self_gravity_gradient = frame.loc_to_bdy.transpose() * models.ellipsoid_gradient_bdy() * frame.loc_to_bdy;
  MatN3 tidal_bdy(n, 3), centrifugal_bdy(n, 3), ltif_bdy(n, 3);
  for (Eigen::Index k = 0; k < n; ++k) {
    const ForcingTerms t = forcing_at(motion.gm_m3_s2, motion.at(k), frame.origin_bdy, fa);
    tidal_bdy.row(k) = t.tidal;
    centrifugal_bdy.row(k) = t.centrifugal;
    ltif_bdy.row(k) = t.ltif;
  }
  s.tidal = rows_to_loc(frame, tidal_bdy);
  s.centrifugal = rows_to_loc(frame, centrifugal_bdy);
  s.ltif = rows_to_loc(frame, ltif_bdy);
  s.effective = s.tidal + s.centrifugal + s.ltif;
  s.effective.rowwise() += s.self_gravity.transpose();
  s.omega = rows_to_loc(frame, motion.omega);
  s.omega_dot = rows_to_loc(frame, motion.omega_dot);
  s.planet = rows_to_loc(frame, motion.planet);
  s.com_acceleration = rows_to_loc(frame, motion.com_acceleration);
  s.magnitude.resize(n);
  s.slope.resize(n);
  s.tidal_magnitude.resize(n);
  std::vector<double> alpha(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    const SlopeAngles a = slope_angles(s.effective.row(k).transpose());
    s.magnitude(k) = a.magnitude_m_s2;
    s.slope(k) = a.slope_rad;
    alpha[static_cast<std::size_t>(k)] = a.deflection_rad;
    s.tidal_magnitude(k) = s.tidal.row(k).norm();
  }
  const auto unwrapped = unwrap_angles(alpha);
  s.deflection = Eigen::Map<const VecX>(unwrapped.data(), n);
  s.delta_slope = s.slope.array() - s.slope(0);
  s.max_index = argmax_abs(s.delta_slope);
  s.strong_duration_s = strong_duration_s(motion.time_s, s.tidal_magnitude, strong_fraction);
  return s;
}

Eigen::Index argmax_abs(const VecX& x) {
  Eigen::Index k = 0;
  x.cwiseAbs().maxCoeff(&k);
  return k;
}

double strong_duration_s(const VecX& t, const VecX& y, double fraction) {
  Eigen::Index peak = 0;
  const double level = fraction * y.maxCoeff(&peak);
  const auto crossing = [&](Eigen::Index inside, Eigen::Index outside) {
    const double w = (y(inside) - level) / (y(inside) - y(outside));
    return t(inside) + w * (t(outside) - t(inside));
  };
  Eigen::Index lo = peak, hi = peak;
  while (lo > 0 && y(lo - 1) >= level) --lo;
  while (hi + 1 < y.size() && y(hi + 1) >= level) ++hi;
  const double start = lo > 0 ? crossing(lo, lo - 1) : t(0);
  const double end = hi + 1 < y.size() ? crossing(hi, hi + 1) : t(y.size() - 1);
  return end - start;
}

}  // namespace tidepile::frames
