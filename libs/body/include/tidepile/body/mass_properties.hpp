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

/// The homogeneous ellipsoid's own: centre of mass at its centre, inertia diagonal with the
/// principal moments (m/5)(b²+c², …) (a ≥ b ≥ c: ascending along x, y, z), axes the identity.
MassProperties ellipsoid_mass_properties(const Ellipsoid& shape, double mass_kg);

/// A rigid body model in BDY: its spheres (none for the ellipsoid), their masses, its mass
/// properties in the construction frame and in BDY, and three attitude markers.
struct RigidModel {
  SphereSet spheres;
  VecX masses_kg;
  MassProperties construction, inertial;
  Eigen::Matrix<long long, 3, 1> marker_index;  ///< sphere indices; −1 where a marker is a surface point
  MatN3 marker_position_m;                      ///< rows, BDY
};

/// `spheres` (in the construction frame, one material, total `mass_kg`) moved to their principal-
/// axis frame with markers from choose_markers; with no spheres, the homogeneous ellipsoid with
/// markers at its surface points on +x, +y, +z.
RigidModel rigid_model(const SphereSet& spheres, const Ellipsoid& shape, double mass_kg);

/// Three surface spheres as attitude markers: the ones farthest along +x, +y and +z of the body
/// frame (so the three are non-coplanar with the centre), of tied ones the nearest the axis.
/// Indices into `spheres`.
std::array<long long, 3> choose_markers(const SphereSet& spheres);

}  // namespace tidepile::body
