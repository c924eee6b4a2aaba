#pragma once
// The terms of the equation of motion in the rotating frame of the asteroid (paper Eq. 5;
// SPEC §2), each one small function that reads like its term. All vectors in one frame (BDY or
// LOC; the formulas are frame-independent); accelerations in m/s².
#include "tidepile/core/vec.hpp"

namespace tidepile::frames {

/// Centrifugal acceleration −ω×(ω×p) at position p from the centre of mass (paper Eq. 5).
inline Vec3 centrifugal(const Vec3& omega, const Vec3& p) { return -omega.cross(omega.cross(p)); }

/// Librational transport inertia force −(dω/dt)×p (paper Eq. 5, "LTIF").
inline Vec3 ltif(const Vec3& omega_dot, const Vec3& p) { return -omega_dot.cross(p); }

/// Coriolis acceleration −2ω×v for a velocity v relative to the rotating frame (paper Eq. 5).
inline Vec3 coriolis(const Vec3& omega, const Vec3& v) { return -2.0 * omega.cross(v); }

/// Point-mass planet's attraction at p: GM (P − p)/|P − p|³, P the planet relative to the centre of mass.
inline Vec3 planet_attraction(double gm_m3_s2, const Vec3& planet, const Vec3& p) {
  const Vec3 d = planet - p;
  return gm_m3_s2 * d / (d.squaredNorm() * d.norm());
}

/// Tidal acceleration F_P(p) − d²R_C/dt² (paper Eq. 5): the planet's pull at p less the centre
/// of mass's acceleration (which the flyby records, so extended-body effects are kept).
inline Vec3 tidal(double gm_m3_s2, const Vec3& planet, const Vec3& p, const Vec3& com_acceleration) {
  return planet_attraction(gm_m3_s2, planet, p) - com_acceleration;
}

/// The state of the asteroid at one instant, in BDY, that the forcing at a site depends on.
struct BodyInstant {
  Vec3 omega;             ///< ω, rad/s
  Vec3 omega_dot;         ///< dω/dt, rad/s²
  Vec3 planet;            ///< planet position relative to the centre of mass, m
  Vec3 com_acceleration;  ///< d²R_C/dt², m/s²
};

/// The terms of F_E at one site (paper Eq. 7), in the frame of the inputs.
struct ForcingTerms {
  Vec3 self_gravity;                                                                      ///< F_A
  Vec3 tidal;                                                                             ///< F_P − d²R_C/dt²
  Vec3 centrifugal;                                                                       ///< −ω×(ω×l)
  Vec3 ltif;                                                                              ///< −(dω/dt)×l
  [[nodiscard]] Vec3 total() const { return self_gravity + tidal + centrifugal + ltif; }  ///< F_E
};

/// Uniform approximation at site l (paper Eq. 7): every term evaluated at the LOC origin.
ForcingTerms forcing_at(double gm_m3_s2, const BodyInstant& body, const Vec3& site, const Vec3& self_gravity);

/// Effective gravity in spherical form (paper Fig. 7): magnitude F, slope angle θ between F_E and
/// the inward normal −z (0 on level ground), deflection α = azimuth of F_E's tangential part in x–y.
struct SlopeAngles {
  double magnitude_m_s2 = 0;
  double slope_rad = 0;
  double deflection_rad = 0;
};
SlopeAngles slope_angles(const Vec3& f_loc);

/// Critical slope θ_C = atan(μ_s) − θ_S (paper Eq. 8), θ_S the pile's resting slope.
inline double critical_slope_rad(double mu_s, double resting_slope_rad) { return std::atan(mu_s) - resting_slope_rad; }

}  // namespace tidepile::frames
