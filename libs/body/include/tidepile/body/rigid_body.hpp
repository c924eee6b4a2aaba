#pragma once
// A rigid body of point masses (the spheres of the model) in the field of a point-mass planet
// at the origin of SPC: translation of the centre of mass, attitude and Euler's equations.
#include "tidepile/core/vec.hpp"

namespace tidepile::body {

/// State of the rigid body. The attitude q maps BDY to SPC (x_SPC = R_C + q x_BDY q*);
/// ω is the angular velocity expressed in BDY.
struct RigidState {
  Vec3 position_m = Vec3::Zero();    ///< R_C in SPC
  Vec3 velocity_m_s = Vec3::Zero();  ///< V_C in SPC
  Quat attitude = Quat::Identity();  ///< BDY → SPC
  Vec3 omega_rad_s = Vec3::Zero();   ///< ω in BDY

  static constexpr int size = 13;  ///< R(3), V(3), q(w, x, y, z), ω(3)
  [[nodiscard]] VecX to_vector() const;
  static RigidState from_vector(const VecX& y);  ///< the quaternion is normalised
};

enum class TorqueModel {
  spheres,           ///< force and torque summed over the spheres: exact for the model
  gravity_gradient,  ///< point-mass force on the centre, second-order torque 3GM/R³ R̂×(I R̂)
};

/// Force on the centre of mass (SPC) and torque about it (BDY).
struct Loads {
  Vec3 force_N = Vec3::Zero();
  Vec3 torque_body_N_m = Vec3::Zero();
};

/// The body as the dynamics sees it: sphere positions and masses in BDY (centre of mass at the
/// origin), the inertia tensor in BDY, and the planet's GM.
class RigidBody {
 public:
  RigidBody(MatN3 position_body_m, VecX mass_kg, Mat3 inertia_body_kg_m2, double planet_gm_m3_s2,
            TorqueModel torque_model);
  /// A body known only by its mass and inertia (the homogeneous ellipsoid): gravity_gradient
  /// loads, which for an ellipsoid omit only the O((size/R)²)-smaller fourth-order torque.
  RigidBody(double mass_kg, Mat3 inertia_body_kg_m2, double planet_gm_m3_s2);

  /// Sum over the spheres of the planet's point-mass attraction. The uniform part M g(R_C) is
  /// split off and the differences g(R_C+ρ)−g(R_C) are formed without cancellation, so the
  /// torque, O((size/R)²) of the single terms, keeps full relative precision.
  [[nodiscard]] Loads sphere_loads(const Vec3& position_m, const Mat3& attitude) const;
  /// Point-mass force GM M R/R³ and the gravity-gradient torque 3GM/R³ R̂×(I R̂) in BDY
  /// (MacCullagh; e.g. Hughes, Spacecraft Attitude Dynamics, §8.2).
  [[nodiscard]] Loads gravity_gradient_loads(const Vec3& position_m, const Mat3& attitude) const;
  [[nodiscard]] Loads loads(const Vec3& position_m, const Mat3& attitude) const;

  /// dy/dt of RigidState::to_vector(): V, F/M, q̇ = ½ q ⊗ (0, ω), ω̇ = I⁻¹(τ − ω × Iω).
  [[nodiscard]] VecX derivative(const VecX& y) const;
  /// dω/dt in BDY from Euler's equations with the torque at this state.
  [[nodiscard]] Vec3 angular_acceleration(const RigidState& s) const;
  /// The same for a known torque (BDY): I⁻¹(τ − ω × Iω).
  [[nodiscard]] Vec3 angular_acceleration(const Vec3& omega_rad_s, const Vec3& torque_body_N_m) const;
  [[nodiscard]] Vec3 acceleration(const RigidState& s) const;

  /// Total energy: translational + rotational + potential of the model (−GM Σ m_i/|R+ρ_i| for
  /// spheres; −GM M/R − GM (tr I − 3 R̂ᵀ I R̂)/(2R³) for the gravity-gradient model).
  [[nodiscard]] double energy_J(const RigidState& s) const;
  /// Total angular momentum about the planet in SPC: M R × V + A I ω.
  [[nodiscard]] Vec3 angular_momentum(const RigidState& s) const;

  [[nodiscard]] double mass_kg() const { return mass_; }
  [[nodiscard]] const Mat3& inertia() const { return inertia_; }
  [[nodiscard]] const MatN3& positions() const { return position_; }
  [[nodiscard]] double gm() const { return gm_; }
  [[nodiscard]] TorqueModel torque_model() const { return model_; }

 private:
  MatN3 position_;
  VecX masses_;
  Mat3 inertia_, inertia_inv_;
  double mass_ = 0, gm_ = 0;  ///< total mass, planet GM
  TorqueModel model_;
};

/// Rotation angle (rad) between two attitudes: 2 atan2(|vec(q₁* q₂)|, |w|).
double attitude_angle_rad(const Quat& a, const Quat& b);

/// The attitude (BDY → SPC) that best maps the markers' body positions onto their positions
/// relative to R_C in SPC (least squares, Kabsch/SVD). Rows: one marker each.
Quat attitude_from_markers(const MatN3& body_positions_m, const MatN3& spc_relative_positions_m);

}  // namespace tidepile::body
