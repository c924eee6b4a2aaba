#include "tidepile/reshape/diagnostics.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "tidepile/body/ellipsoid.hpp"
#include "tidepile/body/mass_properties.hpp"

namespace tidepile::reshape {

namespace {

body::SphereSet sphere_set(const std::vector<Vec3>& position, const dem::Particles& p) {
  body::SphereSet s{to_rows(position), VecX(static_cast<Eigen::Index>(p.size()))};
  for (std::size_t i = 0; i < p.size(); ++i) s.radius_m(static_cast<Eigen::Index>(i)) = p.radius_m[i];
  return s;
}

VecX masses(const dem::Particles& p) {
  return Eigen::Map<const VecX>(p.mass_kg.data(), static_cast<Eigen::Index>(p.size()));
}

}  // namespace

PileState pile_state(const dem::Particles& p) {
  const body::MassProperties mp = body::mass_properties(sphere_set(p.position_m, p), masses(p));
  PileState s;
  s.mass_kg = mp.mass_kg, s.centre_m = mp.centre_of_mass_m;
  s.principal_moments_kg_m2 = mp.principal_moments_kg_m2, s.principal_axes = mp.principal_axes;
  s.shape_factor = body::shape_factor(mp.principal_moments_kg_m2);
  Vec3 momentum = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) momentum += p.mass_kg[i] * p.velocity_m_s[i];
  s.centre_velocity_m_s = momentum / s.mass_kg;
  const Vec3& v_centre = s.centre_velocity_m_s;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // L = Σ m (r − R) × (v − V) + I_s ω_s about the centre of mass.
    s.angular_momentum_kg_m2_s += p.mass_kg[i] * (p.position_m[i] - s.centre_m).cross(p.velocity_m_s[i] - v_centre) +
                                  p.inertia_kg_m2[i] * p.spin_rad_s[i];
    s.kinetic_J +=
        0.5 * p.mass_kg[i] * p.velocity_m_s[i].squaredNorm() + 0.5 * p.inertia_kg_m2[i] * p.spin_rad_s[i].squaredNorm();
  }
  s.omega_rad_s = mp.inertia_kg_m2.ldlt().solve(s.angular_momentum_kg_m2_s);
  // Summed directly, not as kinetic_J − ½ L·ω − ½ M V²: that difference cancels ~10 digits.
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 r = p.position_m[i] - s.centre_m;
    s.internal_kinetic_J += 0.5 * p.mass_kg[i] * (p.velocity_m_s[i] - v_centre - s.omega_rad_s.cross(r)).squaredNorm() +
                            0.5 * p.inertia_kg_m2[i] * (p.spin_rad_s[i] - s.omega_rad_s).squaredNorm();
  }
  return s;
}

Vec3 equivalent_semi_axes_m(const Vec3& m, double mass_kg) {
  const double f = 5.0 / (2.0 * mass_kg);
  return {std::sqrt(f * (m.y() + m.z() - m.x())), std::sqrt(f * (m.x() + m.z() - m.y())),
          std::sqrt(std::max(0.0, f * (m.x() + m.y() - m.z())))};
}

double max_overlap_fraction(const dem::Particles& p) {
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double overlap = p.radius_m[i] + p.radius_m[j] - (p.position_m[j] - p.position_m[i]).norm();
      if (overlap > 0) worst = std::max(worst, overlap / std::min(p.radius_m[i], p.radius_m[j]));
    }
  return worst;
}

Rearrangement rearrangement(const std::vector<Vec3>& start_m, const std::vector<Vec3>& end_m, const dem::Particles& p,
                            double neighbour_gap) {
  const std::size_t n = p.size();
  double mass = 0;
  Vec3 c0 = Vec3::Zero(), c1 = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i)
    mass += p.mass_kg[i], c0 += p.mass_kg[i] * start_m[i], c1 += p.mass_kg[i] * end_m[i];
  c0 /= mass, c1 /= mass;
  // Kabsch (1976): R = V diag(1, 1, det(V Uᵀ)) Uᵀ from the SVD of H = Σ m (a − ā)(b − b̄)ᵀ.
  Mat3 h = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) h += p.mass_kg[i] * (start_m[i] - c0) * (end_m[i] - c1).transpose();
  const Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 d = Mat3::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Mat3 rotation = svd.matrixV() * d * svd.matrixU().transpose();
  std::vector<Vec3> u(n);
  Rearrangement r;
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = (end_m[i] - c1) - rotation * (start_m[i] - c0);
    sum2 += p.mass_kg[i] * u[i].squaredNorm();
  }
  r.rms_residual_m = std::sqrt(sum2 / mass);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 mean = Vec3::Zero();
    int count = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || (start_m[j] - start_m[i]).norm() > (p.radius_m[i] + p.radius_m[j]) * (1 + neighbour_gap)) continue;
      mean += u[j], ++count;
    }
    const double rel = (u[i] - (count > 0 ? Vec3(mean / count) : Vec3::Zero())).norm() / p.radius_m[i];
    r.max_relative_over_radius = std::max(r.max_relative_over_radius, rel);
    if (rel > 0.1) ++r.beyond_tenth_radius;
  }
  return r;
}

}  // namespace tidepile::reshape
