#include "tidepile/frames/gravity.hpp"

#include "tidepile/core/carlson.hpp"
#include "tidepile/core/constants.hpp"

namespace tidepile::frames {

Vec3 sphere_sum_gravity(const MatN3& centres_m, const VecX& radii_m, const VecX& masses_kg, const Vec3& p) {
  Vec3 g = Vec3::Zero();
  for (Eigen::Index i = 0; i < centres_m.rows(); ++i) {
    const Vec3 d = centres_m.row(i).transpose() - p;
    const double r = d.norm();
    const double s = radii_m(i);
    // Shell theorem outside a uniform sphere; linear field inside it.
    const double inv_cube = r >= s ? 1.0 / (r * r * r) : 1.0 / (s * s * s);
    g += gravitational_constant_m3_kg_s2 * masses_kg(i) * inv_cube * d;
  }
  return g;
}

Vec3 EllipsoidGravity::coefficients() const {
  const double a2 = a_m * a_m, b2 = b_m * b_m, c2 = c_m * c_m, abc = a_m * b_m * c_m;
  // ∫₀^∞ du / ((a²+u) Δ(u)) = (2/3) R_D(b², c², a²), Δ² = (a²+u)(b²+u)(c²+u)
  return {2.0 / 3.0 * abc * carlson_rd(b2, c2, a2), 2.0 / 3.0 * abc * carlson_rd(c2, a2, b2),
          2.0 / 3.0 * abc * carlson_rd(a2, b2, c2)};
}

Vec3 EllipsoidGravity::at(const Vec3& p_inside) const {
  return -2.0 * pi * gravitational_constant_m3_kg_s2 * density_kg_m3 * coefficients().cwiseProduct(p_inside);
}

}  // namespace tidepile::frames
