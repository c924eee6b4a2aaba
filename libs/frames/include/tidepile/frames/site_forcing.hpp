#pragma once
// The forcing a surface site feels through a flyby (paper §2.2 Eq. 5–8, §3.2): every term of F_E
// in LOC at each recorded instant, the slope angles, and the derived summaries.
#include <array>
#include <string>
#include <vector>

#include "tidepile/core/vec.hpp"
#include "tidepile/frames/forcing.hpp"
#include "tidepile/frames/gravity.hpp"
#include "tidepile/frames/sites.hpp"

namespace tidepile::frames {

/// The flyby record in the form the forcing needs: everything in BDY at each sample.
struct BodyMotion {
  double gm_m3_s2 = 0;
  double perigee_time_s = 0;
  VecX time_s;
  MatN3 omega, omega_dot;  ///< rad/s, rad/s² in BDY
  MatN3 planet;            ///< planet relative to the centre of mass, BDY, m
  MatN3 com_acceleration;  ///< d²R_C/dt² in BDY, m/s²
  [[nodiscard]] Eigen::Index samples() const { return time_s.size(); }
  [[nodiscard]] BodyInstant at(Eigen::Index k) const;
};

/// Rotates the SPC quantities of a flyby record into BDY with the attitude quaternions (w, x, y, z).
BodyMotion body_motion(double gm_m3_s2, double perigee_time_s, const VecX& time_s, const Eigen::MatrixXd& quaternions,
                       const MatN3& centre_position, const MatN3& centre_acceleration, const MatN3& planet_position,
                       const MatN3& omega_bdy, const MatN3& omega_dot_bdy);

/// Which F_A a stage uses: the spheres' sum, the homogeneous ellipsoid's closed form, or the body
/// model's own (the spheres of a sphere model, the ellipsoid of the ellipsoid model).
enum class SelfGravityModel { body, spheres, ellipsoid };
SelfGravityModel self_gravity_model_from_name(const std::string& name);  ///< InputError for others

/// The asteroid's gravity, both ways (SPEC §2), for sites on its surface.
struct SelfGravityModels {
  MatN3 centres_m;
  VecX radii_m, masses_kg;
  EllipsoidGravity ellipsoid;
  BodyShape shape;
  [[nodiscard]] bool has_spheres() const { return centres_m.rows() > 0; }
  [[nodiscard]] Vec3 spheres_at(const Site& site) const;    ///< BDY
  [[nodiscard]] Vec3 ellipsoid_at(const Site& site) const;  ///< BDY
  [[nodiscard]] Mat3 ellipsoid_gradient_bdy() const;        ///< ∂g/∂x, constant inside the ellipsoid
  /// `body` resolved: spheres when the model has any, else the ellipsoid.
  [[nodiscard]] SelfGravityModel resolved(SelfGravityModel model) const;
  [[nodiscard]] Vec3 at(const Site& site, SelfGravityModel model) const;  ///< BDY, `model` resolved
};

/// The six poles in the order the artifacts record them.
inline constexpr std::array<const char*, 6> six_poles{"p_x", "p_y", "p_z", "-p_x", "-p_y", "-p_z"};

/// Slope angle θ of `field(site)` (a BDY vector) at each of the six poles, rad.
template <class Field>
Eigen::Matrix<double, 6, 1> pole_slopes_rad(const BodyShape& shape, Field&& field) {
  Eigen::Matrix<double, 6, 1> slope;
  for (std::size_t k = 0; k < six_poles.size(); ++k) {
    const Site site = parse_sites(six_poles[k], shape).front();
    slope(static_cast<Eigen::Index>(k)) = slope_angles(site.frame.to_loc(field(site))).slope_rad;
  }
  return slope;
}

/// Everything recorded for one site; vectors in LOC.
struct SiteForcing {
  Vec3 self_gravity, self_gravity_spheres, self_gravity_ellipsoid;  ///< F_A (the one used; both models)
  Mat3 self_gravity_gradient;                                       ///< of the ellipsoid's field, LOC
  MatN3 tidal, centrifugal, ltif, effective;                        ///< the terms and F_E
  /// For the full equation (local stage): ω, dω/dt, the planet relative to the centre of mass and
  /// d²R_C/dt², all in LOC axes; the site itself is at l_loc = frame.to_loc(l) from the centre.
  MatN3 omega, omega_dot, planet, com_acceleration;
  VecX magnitude, slope, deflection, delta_slope, tidal_magnitude;  ///< F, θ, α (unwrapped), Δθ, |tidal|
  Eigen::Index max_index = 0;                                       ///< sample of the largest |Δθ|
  double strong_duration_s = 0;
};

SiteForcing site_forcing(const BodyMotion& motion, const Site& site, const Vec3& self_gravity_bdy,
                         const SelfGravityModels& models, double strong_fraction);

/// Only the slope history of a point (the surface map's inner loop): Δθ(t) = θ(t) − θ(t₀); θ(t₀)
/// goes to `start_slope_rad` when given.
VecX delta_slope_history(const BodyMotion& motion, const Site& site, const Vec3& self_gravity_bdy,
                         double* start_slope_rad = nullptr);

/// Length of the interval around the peak where `series` stays ≥ fraction × its peak, with
/// linearly interpolated crossings; the whole record if it never drops below.
double strong_duration_s(const VecX& time_s, const VecX& series, double fraction);

/// Index of the largest |x|.
Eigen::Index argmax_abs(const VecX& x);

}  // namespace tidepile::frames
