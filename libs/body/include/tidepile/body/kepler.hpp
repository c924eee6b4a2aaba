#pragma once
// Two-body (Kepler) orbit fixed by its perigee: the analytic reference of the flyby.
#include "tidepile/core/vec.hpp"

namespace tidepile::body {

struct KeplerState {
  Vec3 position_m;
  Vec3 velocity_m_s;
};

/// Orbit of a test body about a point mass GM at the origin, in the frame where the perigee lies
/// on +x at t = 0, the velocity there is +y and the angular momentum +z. Elliptic (e < 1) or
/// hyperbolic (e > 1); the parabola (|e − 1| < 1e-9) is refused.
class KeplerOrbit {
 public:
  KeplerOrbit(double gm_m3_s2, double perigee_distance_m, double perigee_speed_m_s);

  [[nodiscard]] double eccentricity() const { return e_; }
  /// a (negative for the hyperbola).
  [[nodiscard]] double semi_major_axis_m() const { return a_; }
  [[nodiscard]] double specific_energy_m2_s2() const { return energy_; }
  [[nodiscard]] double specific_angular_momentum_m2_s() const { return h_; }
  [[nodiscard]] double perigee_distance_m() const { return rp_; }
  /// v∞ (hyperbola), 0 otherwise.
  [[nodiscard]] double v_infinity_m_s() const;
  /// Apogee distance (ellipse), +inf otherwise.
  [[nodiscard]] double apogee_distance_m() const;

  /// Position and velocity at time t after perigee (t < 0: before), from Kepler's equation
  /// M = e sinh H − H (hyperbola) or M = E − e sin E (ellipse), solved by Newton's method.
  [[nodiscard]] KeplerState state_at(double t_s) const;
  /// Time after perigee at which the body is at `distance_m` outbound (> 0). InputError when the
  /// orbit never reaches it.
  [[nodiscard]] double time_to_distance_s(double distance_m) const;

 private:
  double gm_, rp_, vp_, e_, a_, energy_, h_, n_;
};

}  // namespace tidepile::body
