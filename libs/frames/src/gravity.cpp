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

Vec3 EllipsoidGravity::coefficients(double lambda_m2) const {
  const double a2 = a_m * a_m + lambda_m2, b2 = b_m * b_m + lambda_m2, c2 = c_m * c_m + lambda_m2;
  const double abc = a_m * b_m * c_m;
  // ∫_λ^∞ du / ((a²+u) Δ(u)) = (2/3) R_D(b²+λ, c²+λ, a²+λ) (substitute u → u + λ; Carlson 1995 eq. 2.4)
  return {2.0 / 3.0 * abc * carlson_rd(b2, c2, a2), 2.0 / 3.0 * abc * carlson_rd(c2, a2, b2),
          2.0 / 3.0 * abc * carlson_rd(a2, b2, c2)};
}

double EllipsoidGravity::confocal_parameter_m2(const Vec3& p) const {
  const Vec3 axes2(a_m * a_m, b_m * b_m, c_m * c_m);
  const auto excess = [&](double lambda) { return (p.array().square() / (axes2.array() + lambda)).sum() - 1.0; };
  if (excess(0.0) <= 0) return 0.0;
  // excess(λ) falls monotonically from > 0 at λ = 0 to < 0 at λ = |p|²: bisect to round-off.
  double lo = 0, hi = p.squaredNorm();
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Vec3 EllipsoidGravity::at(const Vec3& p) const {
  const double lambda = confocal_parameter_m2(p);
  return -2.0 * pi * gravitational_constant_m3_kg_s2 * density_kg_m3 * coefficients(lambda).cwiseProduct(p);
}

}  // namespace tidepile::frames
