#pragma once
// Mass properties of a set of homogeneous spheres and the body frame they define.
#include <array>

#include "tidepile/body/packing.hpp"
#include "tidepile/core/vec.hpp"

namespace tidepile::body {

struct MassProperties {
  double mass_kg = 0;
  Vec3 centre_of_mass_m = Vec3::Zero();
  Mat3 inertia_kg_m2 = Mat3::Zero();            ///< about the centre of mass, in the frame of the positions
  Vec3 principal_moments_kg_m2 = Vec3::Zero();  ///< ascending: I₁ ≤ I₂ ≤ I₃
  /// Columns: the principal axes (for I₁, I₂, I₃) in the frame of the positions; a proper rotation.
  Mat3 principal_axes = Mat3::Identity();
};

/// Sphere masses proportional to volume (one material) adding up to `total_mass_kg`.
VecX sphere_masses(const SphereSet& spheres, double total_mass_kg);

/// Centre of mass, inertia tensor (each sphere's own (2/5) m s² included, parallel-axis theorem),
/// principal moments sorted ascending and principal axes as a right-handed frame; each axis'
/// sign is chosen so that its largest component is positive (deterministic, stays near x, y, z).
MassProperties mass_properties(const SphereSet& spheres, const VecX& mass_kg);

/// The spheres moved to the body frame: origin at the centre of mass, axes along the principal
/// axes (x: smallest moment, long axis; z: largest moment, short axis).
SphereSet to_body_frame(const SphereSet& spheres, const MassProperties& properties);

/// Three surface spheres as attitude markers: the ones farthest along +x, +y and +z of the body
/// frame (so the three are non-coplanar with the centre). Indices into `spheres`.
std::array<long long, 3> choose_markers(const SphereSet& spheres);

}  // namespace tidepile::body
