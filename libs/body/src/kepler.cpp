#include "tidepile/body/kepler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tidepile/core/error.hpp"

namespace tidepile::body {

KeplerOrbit::KeplerOrbit(double gm, double rp, double vp) : gm_(gm), rp_(rp), vp_(vp) {
  energy_ = 0.5 * vp * vp - gm / rp;  // vis-viva
  h_ = rp * vp;
  e_ = rp * vp * vp / gm - 1.0;  // at perigee: e = r_p v_p² / GM − 1
  if (!(e_ > 0.0))
    throw InputError(
        InputProblem{"parameters", "perigee_speed", fmt::format("{} m/s", vp),
                     fmt::format("above the circular speed {} m/s (eccentricity > 0)", std::sqrt(gm / rp))});
  if (std::abs(e_ - 1.0) < 1e-9)
    throw InputError(InputProblem{"parameters", "perigee_speed", fmt::format("{} m/s", vp),
                                  "not the parabolic speed (|e - 1| >= 1e-9)"});
  a_ = -gm / (2.0 * energy_);
  n_ = std::sqrt(gm / std::abs(a_ * a_ * a_));  // mean motion
}

double KeplerOrbit::v_infinity_m_s() const { return e_ > 1 ? std::sqrt(2.0 * energy_) : 0.0; }

double KeplerOrbit::apogee_distance_m() const {
  return e_ < 1 ? a_ * (1.0 + e_) : std::numeric_limits<double>::infinity();
}

KeplerState KeplerOrbit::state_at(double t) const {
  const double mean_anomaly = n_ * t;
  if (e_ > 1.0) {
    const double abs_a = -a_;
    double H = std::asinh(mean_anomaly / e_);  // start: exact for small e·sinh H − H
    for (int it = 0; it < 100; ++it) {
      const double step = (e_ * std::sinh(H) - H - mean_anomaly) / (e_ * std::cosh(H) - 1.0);
      H -= step;
      if (std::abs(step) <= 1e-15 * std::max(1.0, std::abs(H))) break;
    }
    const double Hdot = n_ / (e_ * std::cosh(H) - 1.0);
    const double root = std::sqrt(e_ * e_ - 1.0);
    // Perifocal coordinates of the hyperbola (e.g. Battin 1999, §4.6).
    return {Vec3(abs_a * (e_ - std::cosh(H)), abs_a * root * std::sinh(H), 0.0),
            Vec3(-abs_a * std::sinh(H) * Hdot, abs_a * root * std::cosh(H) * Hdot, 0.0)};
  }
  const double turns = std::round(mean_anomaly / (2.0 * M_PI));
  const double m = mean_anomaly - 2.0 * M_PI * turns;
  double E = e_ < 0.8 ? m : (m >= 0 ? M_PI : -M_PI);
  for (int it = 0; it < 100; ++it) {
    const double step = (E - e_ * std::sin(E) - m) / (1.0 - e_ * std::cos(E));
    E -= step;
    if (std::abs(step) <= 1e-15 * std::max(1.0, std::abs(E))) break;
  }
  const double Edot = n_ / (1.0 - e_ * std::cos(E));
  const double root = std::sqrt(1.0 - e_ * e_);
  return {Vec3(a_ * (std::cos(E) - e_), a_ * root * std::sin(E), 0.0),
          Vec3(-a_ * std::sin(E) * Edot, a_ * root * std::cos(E) * Edot, 0.0)};
}

double KeplerOrbit::time_to_distance_s(double r) const {
  if (r < rp_ || r > apogee_distance_m())
    throw InputError(
        InputProblem{"parameters", "start_distance/end_distance", fmt::format("{} m", r),
                     fmt::format("between the perigee {} m and the apogee {} m", rp_, apogee_distance_m())});
  if (e_ > 1.0) {
    const double H = std::acosh((r / -a_ + 1.0) / e_);  // r = |a| (e cosh H − 1)
    return (e_ * std::sinh(H) - H) / n_;
  }
  const double E = std::acos(std::clamp((1.0 - r / a_) / e_, -1.0, 1.0));  // r = a (1 − e cos E)
  return (E - e_ * std::sin(E)) / n_;
}

}  // namespace tidepile::body
