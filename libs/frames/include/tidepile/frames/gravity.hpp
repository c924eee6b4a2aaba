#pragma once
// The asteroid's own gravity F_A, two ways (SPEC §2): summed over the spheres of the body model,
// and in closed form for the homogeneous ellipsoid.
#include "tidepile/core/vec.hpp"

namespace tidepile::frames {

/// Gravity at p of uniform spheres (centres, radii, masses): G m (c − p)/|c − p|³ outside a
/// sphere, the linear interior field G m (c − p)/s³ inside it, so it stays finite at contact.
Vec3 sphere_sum_gravity(const MatN3& centres_m, const VecX& radii_m, const VecX& masses_kg, const Vec3& p);

/// Homogeneous ellipsoid of semi-axes a, b, c along x, y, z and density ρ, exact at any point:
/// g = −2πGρ (A_x(λ) x, A_y(λ) y, A_z(λ) z), A_x(λ) = abc ∫_λ^∞ du / ((a²+u) Δ(u)) =
/// (2/3) abc R_D(b²+λ, c²+λ, a²+λ) and cyclically, Δ² = (a²+u)(b²+u)(c²+u); λ = 0 inside and on
/// the surface (Σ A_i = 2), and outside the confocal parameter, the root of Σ x_i²/(a_i²+λ) = 1
/// (Chandrasekhar 1969, Ellipsoidal Figures of Equilibrium, ch. 3 §§18–22; Carlson's R_D form).
struct EllipsoidGravity {
  double a_m, b_m, c_m, density_kg_m3;
  [[nodiscard]] Vec3 coefficients(double lambda_m2 = 0) const;  ///< (A_x, A_y, A_z) at λ
  /// λ of the confocal ellipsoid through p: 0 inside or on the surface.
  [[nodiscard]] double confocal_parameter_m2(const Vec3& p) const;
  [[nodiscard]] Vec3 at(const Vec3& p) const;
};

}  // namespace tidepile::frames
