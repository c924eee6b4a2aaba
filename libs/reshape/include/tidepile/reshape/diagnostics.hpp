#pragma once
// Diagnostics of a rubble pile: inertia tensor and shape factor (paper Eq. 6), spin state, largest
// overlap, rearrangement relative to neighbours.
#include <vector>

#include "tidepile/core/vec.hpp"
#include "tidepile/dem/particles.hpp"

namespace tidepile::reshape {

struct PileState {
  double mass_kg = 0;
  Vec3 centre_m = Vec3::Zero();
  Vec3 centre_velocity_m_s = Vec3::Zero();       ///< of the centre of mass
  Vec3 principal_moments_kg_m2 = Vec3::Zero();   ///< I₁ ≤ I₂ ≤ I₃ (each sphere's own 2/5 m s² included)
  Mat3 principal_axes = Mat3::Identity();        ///< columns, simulation axes
  double shape_factor = 0;                       ///< σ = (I₂ − I₁)/(I₃ − I₁) (paper Eq. 6, Hu et al. 2004)
  Vec3 angular_momentum_kg_m2_s = Vec3::Zero();  ///< about the centre of mass, orbital + sphere spins
  Vec3 omega_rad_s = Vec3::Zero();               ///< I⁻¹ L: the pile's mean angular velocity
  double kinetic_J = 0;                          ///< translational + rotational, all spheres
  /// Kinetic energy of the motion relative to the pile's rigid motion (V, ω = I⁻¹L):
  /// Σ ½ m |v − V − ω × (r − R)|² + ½ I_s |ω_s − ω|², what settling is to remove.
  double internal_kinetic_J = 0;
};

PileState pile_state(const dem::Particles& p);

/// Semi-axes (a ≥ b ≥ c) of the homogeneous ellipsoid with these principal moments and mass:
/// I₁ = M(b² + c²)/5 etc., so a² = 5(I₂ + I₃ − I₁)/(2M).
Vec3 equivalent_semi_axes_m(const Vec3& principal_moments_kg_m2, double mass_kg);

/// Largest overlap between two spheres, as a fraction of the smaller radius (0 when none touch).
double max_overlap_fraction(const dem::Particles& p);

/// Rearrangement between two configurations of the same spheres, with the best-fit rigid motion
/// removed (mass-weighted Kabsch fit): u_i = residual displacement of sphere i; its displacement
/// relative to its neighbours (spheres within (s_i + s_j)(1 + gap) at the start) is
/// |u_i − mean_j u_j|.
struct Rearrangement {
  double max_relative_over_radius = 0;  ///< max_i |u_i − ⟨u_j⟩| / s_i
  long long beyond_tenth_radius = 0;    ///< spheres whose relative displacement exceeds 0.1 s_i
  double rms_residual_m = 0;            ///< rms |u_i| (mass-weighted)
};
Rearrangement rearrangement(const std::vector<Vec3>& start_m, const std::vector<Vec3>& end_m, const dem::Particles& p,
                            double neighbour_gap = 0.05);

}  // namespace tidepile::reshape
