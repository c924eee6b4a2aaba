#pragma once
// The asteroid's own gravity F_A, two ways (SPEC §2): summed over the spheres of the body model,
// and in closed form for the homogeneous ellipsoid.
#include "tidepile/core/vec.hpp"

namespace tidepile::frames {

/// Gravity at p of uniform spheres (centres, radii, masses): G m (c − p)/|c − p|³ outside a
/// sphere, the linear interior field G m (c − p)/s³ inside it, so it stays finite at contact.
Vec3 sphere_sum_gravity(const MatN3& centres_m, const VecX& radii_m, const VecX& masses_kg, const Vec3& p);

/// Homogeneous ellipsoid of semi-axes a, b, c along x, y, z and density ρ, at a point inside or on
/// its surface: g = −2πGρ (A_x x, A_y y, A_z z), A_x = (2/3) abc R_D(b², c², a²) and cyclically
/// (Chandrasekhar 1969, Ellipsoidal Figures of Equilibrium, ch. 3; Carlson's R_D form). Σ A_i = 2.
struct EllipsoidGravity {
  double a_m, b_m, c_m, density_kg_m3;
  [[nodiscard]] Vec3 coefficients() const;  ///< (A_x, A_y, A_z)
  [[nodiscard]] Vec3 at(const Vec3& p_inside) const;
};

}  // namespace tidepile::frames
