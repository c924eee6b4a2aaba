#include "tidepile/body/mass_properties.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "tidepile/core/error.hpp"

namespace tidepile::body {

VecX sphere_masses(const SphereSet& spheres, double total_mass_kg) {
  const VecX volume = spheres.radius_m.array().cube();
  return volume * (total_mass_kg / volume.sum());
}

MassProperties mass_properties(const SphereSet& spheres, const VecX& mass_kg) {
  MassProperties mp;
  mp.mass_kg = mass_kg.sum();
  mp.centre_of_mass_m = (spheres.centre_m.transpose() * mass_kg) / mp.mass_kg;
  for (Eigen::Index i = 0; i < spheres.size(); ++i) {
    const Vec3 r = spheres.centre_m.row(i).transpose() - mp.centre_of_mass_m;
    const double own = 0.4 * spheres.radius_m(i) * spheres.radius_m(i);  // (2/5) m s² of a solid sphere
    mp.inertia_kg_m2 += mass_kg(i) * ((r.squaredNorm() + own) * Mat3::Identity() - r * r.transpose());
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(mp.inertia_kg_m2);  // eigenvalues ascending
  mp.principal_moments_kg_m2 = eig.eigenvalues();
  Mat3 axes = eig.eigenvectors();
  for (int k = 0; k < 3; ++k) {
    Eigen::Index largest = 0;
    axes.col(k).cwiseAbs().maxCoeff(&largest);
    if (axes(largest, k) < 0) axes.col(k) = -axes.col(k);
  }
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);  // right-handed
  mp.principal_axes = axes;
  return mp;
}

SphereSet to_body_frame(const SphereSet& spheres, const MassProperties& p) {
  SphereSet out = spheres;
  // Row form of x_body = Aᵀ (x − com): rows times A.
  out.centre_m = (spheres.centre_m.rowwise() - p.centre_of_mass_m.transpose()) * p.principal_axes;
  return out;
}

std::array<long long, 3> choose_markers(const SphereSet& spheres) {
  std::array<long long, 3> markers{};
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Index best = 0;
    spheres.centre_m.col(axis).maxCoeff(&best);
    markers[static_cast<std::size_t>(axis)] = best;
  }
  Mat3 m;
  for (int k = 0; k < 3; ++k) m.col(k) = spheres.centre_m.row(markers[static_cast<std::size_t>(k)]).transpose();
  const double volume = std::abs(m.determinant());
  if (!(volume > 1e-3 * m.col(0).norm() * m.col(1).norm() * m.col(2).norm()))
    throw InputError("markers: the spheres farthest along x, y and z are nearly coplanar with the centre");
  return markers;
}

}  // namespace tidepile::body
