#pragma once
// Tri-axial ellipsoid geometry and the mass properties of the homogeneous ellipsoid.
#include "tidepile/core/vec.hpp"

namespace tidepile::body {

/// Ellipsoid x²/a² + y²/b² + z²/c² = 1 centred at the origin, axes along x, y, z.
struct Ellipsoid {
  Vec3 semi_axes_m;  ///< (a, b, c)

  /// Semi-axes in the given ratios with the volume of a sphere of radius `equivalent_radius_m`.
  static Ellipsoid from_ratios(const Vec3& ratios, double equivalent_radius_m);

  [[nodiscard]] double volume_m3() const;
  /// Σ (x_i/a_i)²: < 1 inside, 1 on the surface.
  [[nodiscard]] double level(const Vec3& point_m) const;
  [[nodiscard]] bool contains(const Vec3& point_m) const { return level(point_m) <= 1.0; }
  /// The surface point along the ray from the centre through `direction`.
  [[nodiscard]] Vec3 surface_point(const Vec3& direction) const;
  /// Outward unit normal at a surface point.
  [[nodiscard]] Vec3 outward_normal(const Vec3& surface_point_m) const;
};

/// Mass properties of the homogeneous ellipsoid of mass `mass_kg`: principal moments
/// (m/5)(b²+c², a²+c², a²+b²) (e.g. Landau & Lifshitz, Mechanics §32).
Vec3 homogeneous_principal_moments(const Ellipsoid& shape, double mass_kg);

/// Shape factor σ = (I₂ − I₁)/(I₃ − I₁) of sorted principal moments (paper Eq. 6, Hu et al. 2004).
double shape_factor(const Vec3& principal_moments);

}  // namespace tidepile::body
