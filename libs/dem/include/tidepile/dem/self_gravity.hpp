#pragma once
// Mutual gravity of the particles as a DEM force term (issue 10): direct summation or a
// Barnes–Hut octree, deterministic for any thread count (each particle sums its partners in a
// fixed order, one thread per particle).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tidepile/core/vec.hpp"
#include "tidepile/dem/force_terms.hpp"

namespace tidepile::dem {

enum class GravityMethod {
  direct,  ///< Σ over all partners in index order, O(N²)
  tree,    ///< Barnes–Hut octree, monopoles, opening angle θ (O(N log N))
};
GravityMethod gravity_method_from_name(const std::string& name);  ///< "direct" or "tree"; InputError otherwise

struct SelfGravityOptions {
  double g_m3_kg_s2 = 6.67430e-11;  ///< gravitational constant (CODATA 2018)
  GravityMethod method = GravityMethod::direct;
  /// Barnes–Hut opening angle: a cell of side l whose centre of mass lies at distance d from the
  /// particle and δ from the cell's centre is taken as one point mass when l/θ + δ < d (Barnes 1994)
  /// and the particle lies outside the cell; otherwise it is opened. Monopole error ~ θ²; measured on
  /// 3000 random spheres (tests/reshape): see docs/reshape.md for the bounds the test holds.
  double opening_angle = 0.5;
  int leaf_size = 8;  ///< particles per leaf, summed directly
  /// Steps between exact evaluations (1: every step). In between, each particle's last exact
  /// acceleration is turned with the pile's rigid rotation since then, a_i(t) = R(ω (t − t_k)) a_i(t_k),
  /// ω = I⁻¹L of the moving particles at t_k: exact for a rigidly rotating pile, and in error by the
  /// pile's deformation within the interval, which every exact evaluation measures
  /// (SelfGravity::max_prediction_error; docs/reshape.md).
  int refresh_interval = 1;
};

/// The pair rule (finite for touching or overlapping spheres): two spheres of radii s_i, s_j at
/// distance r attract as point masses for r ≥ s_i + s_j (exact for uniform spheres that do not
/// overlap, Newton's shell theorem); for r < s_i + s_j as a point in a uniform sphere of radius
/// R = s_i + s_j: acceleration of i toward j is G m_j r / R³ (Gauss's law), zero at r = 0, continuous
/// at contact. Potential: −G m_i m_j / r outside, −G m_i m_j (3R² − r²)/(2R³) inside (continuous).
/// Self-interaction vanishes (r = 0) without a branch.
class SelfGravity final : public ForceTerm {
 public:
  SelfGravity(std::vector<double> radius_m, SelfGravityOptions options = {});
  [[nodiscard]] std::string name() const override { return "self_gravity"; }
  void add_forces(const ForceContext& context, std::span<Vec3> force_N) const override;
  [[nodiscard]] const SelfGravityOptions& options() const { return options_; }
  /// Largest error of the rotated accelerations found at an exact evaluation so far:
  /// max_i |a_i,predicted − a_i,exact| / rms_i |a_i,exact| (0 while refresh_interval = 1).
  [[nodiscard]] double max_prediction_error() const { return max_prediction_error_; }

 private:
  void refresh(const ForceContext& context) const;

  std::vector<double> radius_m_;
  SelfGravityOptions options_;
  // The last exact evaluation (refresh_interval > 1): a force term's add_forces is const, and this
  // is a cache of its own results, not state of the scene.
  mutable std::int64_t refreshed_step_ = -1;
  mutable double refreshed_time_s_ = 0;
  mutable Vec3 spin_rad_s_ = Vec3::Zero();
  mutable std::vector<Vec3> acceleration_m_s2_;
  mutable double max_prediction_error_ = 0;
};

/// Accelerations (m/s²) of every particle by the same rule and method as SelfGravity (for tests and
/// diagnostics); thread-count independent.
std::vector<Vec3> self_gravity_accelerations(std::span<const Vec3> position_m, std::span<const double> mass_kg,
                                             std::span<const double> radius_m, const SelfGravityOptions& options);

/// Total gravitational potential energy (J) of the particles by the pair rule above (direct
/// summation, pairs i < j in index order).
double self_gravity_potential_J(std::span<const Vec3> position_m, std::span<const double> mass_kg,
                                std::span<const double> radius_m, double g_m3_kg_s2);

}  // namespace tidepile::dem
