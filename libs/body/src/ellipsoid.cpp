#include "tidepile/body/ellipsoid.hpp"

#include <cmath>

namespace tidepile::body {

Ellipsoid Ellipsoid::from_ratios(const Vec3& ratios, double equivalent_radius_m) {
  // Volume (4/3)π abc equals (4/3)π R³: scale the ratios by R / (product of ratios)^(1/3).
  const double scale = equivalent_radius_m / std::cbrt(ratios.prod());
  return Ellipsoid{ratios * scale};
}

double Ellipsoid::volume_m3() const { return 4.0 / 3.0 * M_PI * semi_axes_m.prod(); }

double Ellipsoid::level(const Vec3& point_m) const { return point_m.cwiseQuotient(semi_axes_m).squaredNorm(); }

Vec3 Ellipsoid::surface_point(const Vec3& direction) const { return direction / std::sqrt(level(direction)); }

Vec3 Ellipsoid::outward_normal(const Vec3& surface_point_m) const {
  // Gradient of the level function: (x/a², y/b², z/c²).
  return surface_point_m.cwiseQuotient(semi_axes_m.cwiseAbs2()).normalized();
}

Vec3 homogeneous_principal_moments(const Ellipsoid& shape, double mass_kg) {
  const Vec3 sq = shape.semi_axes_m.cwiseAbs2();
  return mass_kg / 5.0 * Vec3(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y());
}

double shape_factor(const Vec3& m) { return (m.y() - m.x()) / (m.z() - m.x()); }

}  // namespace tidepile::body
