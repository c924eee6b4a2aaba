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

MassProperties ellipsoid_mass_properties(const Ellipsoid& shape, double mass_kg) {
  MassProperties mp;
  mp.mass_kg = mass_kg;
  mp.principal_moments_kg_m2 = homogeneous_principal_moments(shape, mass_kg);
  mp.inertia_kg_m2 = mp.principal_moments_kg_m2.asDiagonal();
  return mp;
}

RigidModel rigid_model(const SphereSet& spheres, const Ellipsoid& shape, double mass_kg) {
  RigidModel m;
  m.marker_position_m.resize(3, 3);
  if (spheres.size() == 0) {
    m.spheres = spheres;
    m.masses_kg = VecX(0);
    m.construction = m.inertial = ellipsoid_mass_properties(shape, mass_kg);
    m.marker_index.setConstant(-1);
    m.marker_position_m = shape.semi_axes_m.asDiagonal();
    return m;
  }
  m.masses_kg = sphere_masses(spheres, mass_kg);
  m.construction = mass_properties(spheres, m.masses_kg);
  m.spheres = to_body_frame(spheres, m.construction);
  m.inertial = mass_properties(m.spheres, m.masses_kg);
  const auto markers = choose_markers(m.spheres);
  for (int k = 0; k < 3; ++k) {
    m.marker_index(k) = markers[static_cast<std::size_t>(k)];
    m.marker_position_m.row(k) = m.spheres.centre_m.row(markers[static_cast<std::size_t>(k)]);
  }
  return m;
}

std::array<long long, 3> choose_markers(const SphereSet& spheres) {
  std::array<long long, 3> markers{};
  for (int axis = 0; axis < 3; ++axis) {
    // Of the spheres tied for farthest (a symmetric lattice has several), the one nearest the axis.
    const double farthest = spheres.centre_m.col(axis).maxCoeff();
    const double tie = 1e-9 * std::abs(farthest);
    Eigen::Index best = -1;
    double best_off_axis = 0;
    for (Eigen::Index i = 0; i < spheres.size(); ++i) {
      if (spheres.centre_m(i, axis) < farthest - tie) continue;
      const double off_axis = spheres.centre_m.row(i).squaredNorm() - std::pow(spheres.centre_m(i, axis), 2);
      if (best < 0 || off_axis < best_off_axis) best = i, best_off_axis = off_axis;
    }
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
