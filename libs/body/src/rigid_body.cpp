#include "tidepile/body/rigid_body.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace tidepile::body {

VecX RigidState::to_vector() const {
  VecX y(size);
  y << position_m, velocity_m_s, attitude.w(), attitude.x(), attitude.y(), attitude.z(), omega_rad_s;
  return y;
}

RigidState RigidState::from_vector(const VecX& y) {
  RigidState s;
  s.position_m = y.segment<3>(0);
  s.velocity_m_s = y.segment<3>(3);
  s.attitude = Quat(y(6), y(7), y(8), y(9)).normalized();
  s.omega_rad_s = y.segment<3>(10);
  return s;
}

RigidBody::RigidBody(MatN3 position_body_m, VecX mass_kg, Mat3 inertia_body_kg_m2, double planet_gm_m3_s2,
                     TorqueModel torque_model)
    : position_(std::move(position_body_m)),
      masses_(std::move(mass_kg)),
      inertia_(inertia_body_kg_m2),
      inertia_inv_(inertia_body_kg_m2.inverse()),
      mass_(masses_.sum()),
      gm_(planet_gm_m3_s2),
      model_(torque_model) {}

RigidBody::RigidBody(double mass_kg, Mat3 inertia_body_kg_m2, double planet_gm_m3_s2)
    : position_(0, 3),
      masses_(0),
      inertia_(inertia_body_kg_m2),
      inertia_inv_(inertia_body_kg_m2.inverse()),
      mass_(mass_kg),
      gm_(planet_gm_m3_s2),
      model_(TorqueModel::gravity_gradient) {}

namespace {

/// 1/s³ − 1/r³ for s = |R + ρ|, r = |R|, without cancellation:
/// r − s = −(2R·ρ + ρ²)/(r + s) and r³ − s³ = (r − s)(r² + rs + s²).
double inverse_cube_difference(const Vec3& R, double r, const Vec3& rho, double s) {
  const double r_minus_s = -(2.0 * R.dot(rho) + rho.squaredNorm()) / (r + s);
  return r_minus_s * (r * r + r * s + s * s) / (r * r * r * s * s * s);
}

/// 1/s − 1/r = (r − s)/(r s), likewise.
double inverse_difference(const Vec3& R, double r, const Vec3& rho, double s) {
  return -(2.0 * R.dot(rho) + rho.squaredNorm()) / ((r + s) * r * s);
}

}  // namespace

Loads RigidBody::sphere_loads(const Vec3& R, const Mat3& A) const {
  const double r = R.norm();
  Vec3 tidal_force = Vec3::Zero();  // Σ m_i [g(R+ρ_i) − g(R)] / (−GM)
  Vec3 torque = Vec3::Zero();       // Σ ρ_i × m_i g(R+ρ_i) / (−GM), in SPC
  for (Eigen::Index i = 0; i < position_.rows(); ++i) {
    const Vec3 rho = A * position_.row(i).transpose();
    const double s = (R + rho).norm();
    const double d = inverse_cube_difference(R, r, rho, s);
    // g(R+ρ) = −GM (R+ρ)/s³ = −GM [(R+ρ)/r³ + (R+ρ)(1/s³ − 1/r³)]; Σ m ρ = 0 drops ρ/r³ from the
    // force, and ρ × ρ = 0 with Σ m ρ = 0 leaves only d ρ × R in the torque.
    tidal_force += masses_(i) * d * (R + rho);
    torque += masses_(i) * d * rho.cross(R);
  }
  Loads loads;
  loads.force_N = -gm_ * (mass_ * R / (r * r * r) + tidal_force);
  loads.torque_body_N_m = A.transpose() * (-gm_ * torque);
  return loads;
}

Loads RigidBody::gravity_gradient_loads(const Vec3& R, const Mat3& A) const {
  const double r = R.norm();
  const Vec3 u = A.transpose() * (R / r);  // R̂ in BDY
  Loads loads;
  loads.force_N = -gm_ * mass_ * R / (r * r * r);
  loads.torque_body_N_m = 3.0 * gm_ / (r * r * r) * u.cross(inertia_ * u);
  return loads;
}

Loads RigidBody::loads(const Vec3& R, const Mat3& A) const {
  return model_ == TorqueModel::spheres ? sphere_loads(R, A) : gravity_gradient_loads(R, A);
}

VecX RigidBody::derivative(const VecX& y) const {
  const Quat q_raw(y(6), y(7), y(8), y(9));
  const RigidState s = RigidState::from_vector(y);
  const Loads l = loads(s.position_m, s.attitude.toRotationMatrix());
  const Vec3 w = s.omega_rad_s;
  // q̇ = ½ q ⊗ (0, ω_BDY) on the unnormalised q, so that |q| is an invariant of the flow.
  const Quat qdot = q_raw * Quat(0.0, w.x(), w.y(), w.z());
  VecX dy(RigidState::size);
  dy.segment<3>(0) = s.velocity_m_s;
  dy.segment<3>(3) = l.force_N / mass_;
  dy.segment<4>(6) << 0.5 * qdot.w(), 0.5 * qdot.x(), 0.5 * qdot.y(), 0.5 * qdot.z();
  dy.segment<3>(10) = angular_acceleration(w, l.torque_body_N_m);
  return dy;
}

Vec3 RigidBody::angular_acceleration(const RigidState& s) const {
  return angular_acceleration(s.omega_rad_s, loads(s.position_m, s.attitude.toRotationMatrix()).torque_body_N_m);
}

Vec3 RigidBody::angular_acceleration(const Vec3& w, const Vec3& torque) const {
  return inertia_inv_ * (torque - w.cross(inertia_ * w));  // Euler's equations
}

Vec3 RigidBody::acceleration(const RigidState& s) const {
  return loads(s.position_m, s.attitude.toRotationMatrix()).force_N / mass_;
}

double RigidBody::energy_J(const RigidState& s) const {
  const Vec3& R = s.position_m;
  const double r = R.norm();
  const double kinetic = 0.5 * mass_ * s.velocity_m_s.squaredNorm() + 0.5 * s.omega_rad_s.dot(inertia_ * s.omega_rad_s);
  double potential = -gm_ * mass_ / r;
  if (model_ == TorqueModel::spheres) {
    const Mat3 A = s.attitude.toRotationMatrix();
    double tidal = 0;
    for (Eigen::Index i = 0; i < position_.rows(); ++i) {
      const Vec3 rho = A * position_.row(i).transpose();
      tidal += masses_(i) * inverse_difference(R, r, rho, (R + rho).norm());
    }
    potential -= gm_ * tidal;
  } else {
    const Vec3 u = s.attitude.conjugate() * (R / r);
    potential -= gm_ * (inertia_.trace() - 3.0 * u.dot(inertia_ * u)) / (2.0 * r * r * r);  // MacCullagh
  }
  return kinetic + potential;
}

Vec3 RigidBody::angular_momentum(const RigidState& s) const {
  return mass_ * s.position_m.cross(s.velocity_m_s) + s.attitude * (inertia_ * s.omega_rad_s);
}

double attitude_angle_rad(const Quat& a, const Quat& b) {
  const Quat d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

Quat attitude_from_markers(const MatN3& body, const MatN3& spc) {
  // Kabsch: H = Σ b_k s_kᵀ... here A = V diag(1,1,det) Uᵀ with H = Bᵀ S = U Σ Vᵀ.
  const Mat3 H = body.transpose() * spc;
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return Quat(Mat3(svd.matrixV() * D * svd.matrixU().transpose())).normalized();
}

}  // namespace tidepile::body
