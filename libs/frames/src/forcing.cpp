#include "tidepile/frames/forcing.hpp"

#include <cmath>

namespace tidepile::frames {

ForcingTerms forcing_at(double gm_m3_s2, const BodyInstant& body, const Vec3& site, const Vec3& self_gravity) {
  // Paper Eq. 7: F_E = F_A + F_P − d²R_C/dt² − ω×(ω×l) − (dω/dt)×l
  return {self_gravity, tidal(gm_m3_s2, body.planet, site, body.com_acceleration), centrifugal(body.omega, site),
          ltif(body.omega_dot, site)};
}

SlopeAngles slope_angles(const Vec3& f_loc) {
  SlopeAngles s;
  s.magnitude_m_s2 = f_loc.norm();
  const double tangential = std::hypot(f_loc.x(), f_loc.y());
  // atan2 of (tangential, inward) rather than acos: accurate for the tiny slopes of interest.
  s.slope_rad = std::atan2(tangential, -f_loc.z());
  s.deflection_rad = tangential > 0 ? std::atan2(f_loc.y(), f_loc.x()) : 0.0;
  return s;
}

}  // namespace tidepile::frames
